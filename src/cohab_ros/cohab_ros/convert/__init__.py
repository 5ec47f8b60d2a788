"""Conversions between cohab_msgs messages and cohab_core types: one module per family.

The only place messages are read or built; every node and tool converts through it. It needs
the generated ``cohab_msgs`` classes but never rclpy, so it is tested without a ROS graph.

- ``names``: the one name validator and the size bounds every module applies;
- ``goals``: GroundAtom, GoalLiteral, Goal, GoalDistribution;
- ``observations``: HumanAction, BeliefState;
- ``profiles``: ResourceProfile, ResourceProfiles;
- ``predicted``: PredictedPlan, PredictedPlans;
- ``robot``: RobotState, RobotPlan, PlanStep, ExecutePlanStep, the pose goal (PoseStamped);
- ``negotiation``: NegotiationRequest, NegotiationResponse, StepInterval;
- ``world``: AgentAction, ActionOutcome, ResourceHolder, ResourceConflict, WorldStep.

A malformed incoming message raises ``cohab_core.errors.MessageError`` whose text is one line
naming the message field, e.g. ``ResourceProfiles.profiles[2].probability[5]: nan is not in
[0, 1]``; the node that took it from a topic logs it after the topic's name. A bad
value is quoted as a ``repr`` cut to ``names.SHOWN_LENGTH`` characters. PDDL names are
case-insensitive: names read from messages are stripped and lower-cased.
"""
