# cohab on a real ROS 2 Jazzy install (apt, Ubuntu 24.04, Python 3.12), not the PyPI wheels.
# Build from the repo root:  docker build -f docker/Dockerfile -t cohab .
# Run the graph:             docker run --rm -it cohab
FROM ros:jazzy-ros-base-noble

SHELL ["/bin/bash", "-o", "pipefail", "-c"]
ENV DEBIAN_FRONTEND=noninteractive \
    ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST \
    PIP_DISABLE_PIP_VERSION_CHECK=1

# Build tools and the ROS packages the nodes use beyond ros-base (launch, rosbag2, lifecycle
# are in ros-base already).
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      build-essential \
      python3-pip \
      python3-colcon-common-extensions \
      ros-jazzy-domain-coordinator \
 && rm -rf /var/lib/apt/lists/*

# Python dependencies that apt does not provide in the versions needed (ortools needs
# numpy >= 2), pinned by the repo's requirements.txt used as a constraints file (its ROS wheel
# lines are for the PyPI-wheel setup and are ignored here). --ignore-installed installs beside
# Debian's python3-* packages in /usr/local instead of trying to uninstall them.
COPY requirements.txt /tmp/cohab-requirements.txt
RUN pip3 install --no-cache-dir --break-system-packages --ignore-installed \
      -c /tmp/cohab-requirements.txt \
      ortools fast-downward.translate rosbags PyYAML numpy pytest hypothesis matplotlib tqdm \
 && rm /tmp/cohab-requirements.txt

WORKDIR /cohab
COPY src/ /cohab/src/
RUN source /opt/ros/jazzy/setup.bash \
 && colcon build --base-paths src --cmake-args -DBUILD_TESTING=OFF \
      --packages-select cohab_msgs cohab_scenarios cohab_core cohab_ros cohab_belief \
      cohab_recognition cohab_planner cohab_sim cohab_viz cohab_bringup cohab_eval \
 && rm -rf build log

COPY docker/entrypoint.sh /cohab_entrypoint.sh
ENTRYPOINT ["/cohab_entrypoint.sh"]
CMD ["ros2", "launch", "cohab_bringup", "cohab.launch.py"]
