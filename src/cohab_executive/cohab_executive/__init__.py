"""cohab_executive: the robot executes its plan, one ROS 2 action goal per plan step."""
