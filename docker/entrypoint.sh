#!/bin/bash
# Container entrypoint: ROS 2 Jazzy plus the cohab workspace, then the command (default: launch).
set -e
# setup scripts read unset variables
set +u
# shellcheck source=/dev/null
source /opt/ros/jazzy/setup.bash
# shellcheck source=/dev/null
source /cohab/install/setup.bash
exec "$@"
