cmake_minimum_required(VERSION 3.8)
project(cohab_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/HumanAction.msg"
  "msg/GroundAtom.msg"
  "msg/GoalLiteral.msg"
  "msg/Goal.msg"
  "msg/BeliefState.msg"
  "msg/GoalDistribution.msg"
  "msg/ResourceProfile.msg"
  "msg/ResourceProfiles.msg"
  "msg/PlanStep.msg"
  "msg/ObjectiveTerm.msg"
  "msg/RobotPlan.msg"
  "msg/StepInterval.msg"
  "msg/NegotiationRequest.msg"
  "msg/NegotiationResponse.msg"
  "msg/AgentAction.msg"
  "msg/ActionOutcome.msg"
  "msg/ResourceConflict.msg"
  "msg/ResourceHolder.msg"
  "msg/WorldStep.msg"
  "msg/RobotState.msg"
  "msg/PredictedPlan.msg"
  "msg/PredictedPlans.msg"
  "srv/PlanRequest.srv"
  "srv/ResetBelief.srv"
  "action/ExecutePlanStep.action"
  DEPENDENCIES builtin_interfaces std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
