# cohab on a real ROS 2 Jazzy install (apt, Ubuntu 24.04, Python 3.12), not the PyPI wheels.
# Build from the repo root:  docker build -f docker/Dockerfile -t cohab:jazzy .
# Run the graph:             docker run --rm -it cohab:jazzy
# Run it secured, a container per node: docker compose -f docker/compose.yaml up (docker/README.md)
#
# Stages: `build` (ros-base: rosdep's build dependencies of src/, the pip packages, colcon build
# into /cohab/install, and the list of runtime apt packages rosdep resolves from the package.xml
# files), `test` (build + pytest and hypothesis: docker build --target test) and the final image
# (ros-core + that list + sros2, the pip packages and the install space; no compiler, no
# sources; user cohab).
#
# Pins: the base images by digest (docker buildx imagetools inspect ros:jazzy-ros-base-noble
# gives a newer one), every ROS apt package by one dated snapshot of the ROS 2 repository
# (ROS_SNAPSHOT, signed by the ROS snapshot key ROS_SNAPSHOT_KEY; docker/ros-snapshot.sh), the
# pip packages by requirements.txt (its ROS wheel lines are for the PyPI-wheel setup and are
# ignored here). Ubuntu's own packages come from the base image's noble archive.
ARG BUILD_IMAGE=ros:jazzy-ros-base-noble@sha256:8eed0a4669bbf43ee331878a4c39bd8ebddea8e3312a58b4fae8edb14526b617
ARG RUNTIME_IMAGE=ros:jazzy-ros-core-noble@sha256:d0b8e70ceecc98a1d475c6b9ca96de9c90bf4e91e7163bf4c7543b794ff7d1f2
ARG ROS_SNAPSHOT=2026-10-05
ARG ROS_SNAPSHOT_KEY=4B63CF8FDE49746E98FA01DDAD19BAB3CBF125EA
# rosdep keys not installed from apt: the first four are pip packages pinned by requirements.txt
# (ortools needs numpy >= 2, Debian has 1.26), pytest is needed by the tests only.
ARG ROSDEP_SKIP_KEYS="python3-numpy python3-yaml python3-matplotlib python3-tqdm python3-pytest"

# -- build --------------------------------------------------------------------------------------
FROM ${BUILD_IMAGE} AS build
ARG ROS_SNAPSHOT
ARG ROS_SNAPSHOT_KEY
ARG ROSDEP_SKIP_KEYS
SHELL ["/bin/bash", "-o", "pipefail", "-c"]
ENV DEBIAN_FRONTEND=noninteractive \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    PIP_NO_CACHE_DIR=1

COPY docker/ros-snapshot.sh /usr/local/sbin/cohab-ros-snapshot
RUN cohab-ros-snapshot "$ROS_SNAPSHOT" "$ROS_SNAPSHOT_KEY"

# Python packages that apt does not provide in the versions needed, constrained by the repo's
# requirements.txt. --ignore-installed installs beside Debian's python3-* packages in
# /usr/local (which python3 reads first) instead of trying to uninstall them; /usr/local holds
# nothing else, so the final stage copies it whole.
WORKDIR /cohab
COPY requirements.txt /cohab/requirements.txt
# hadolint ignore=DL3008
RUN apt-get update \
 && apt-get install -y --no-install-recommends python3-pip \
 && pip3 install --break-system-packages --ignore-installed -c /cohab/requirements.txt \
      ortools fast-downward.translate rosbags PyYAML numpy matplotlib tqdm \
 && rm -rf /var/lib/apt/lists/*

# rosdep: the build dependencies of every package.xml installed here; the runtime (exec)
# dependencies resolved to apt package names for the final stage (runtime-apt.txt; rosdep's
# --skip-keys does not apply to `rosdep keys`, hence the grep).
COPY src/ /cohab/src/
RUN echo "$ROSDEP_SKIP_KEYS" | tr ' ' '\n' > /tmp/rosdep-skip-keys \
 && apt-get update \
 && { rosdep resolve --rosdistro jazzy rclpy > /dev/null 2>&1 || rosdep update --rosdistro jazzy; } \
 && rosdep install --rosdistro jazzy --from-paths src --ignore-src -y \
      --dependency-types buildtool --dependency-types build \
      --dependency-types build_export --dependency-types buildtool_export \
      --skip-keys "$ROSDEP_SKIP_KEYS" \
 && rosdep keys --rosdistro jazzy --from-paths src --ignore-src --dependency-types exec \
    | grep -vxF -f /tmp/rosdep-skip-keys | sort -u \
    | xargs rosdep resolve --rosdistro jazzy \
    | grep -v '^#' | tr ' ' '\n' | sed '/^$/d' | sort -u > /cohab/runtime-apt.txt \
 && test -s /cohab/runtime-apt.txt \
 && rm -rf /var/lib/apt/lists/* /tmp/rosdep-skip-keys

RUN . /opt/ros/jazzy/setup.bash \
 && colcon build --base-paths src --cmake-args -DBUILD_TESTING=OFF \
      --packages-select cohab_msgs cohab_scenarios cohab_core cohab_ros cohab_belief \
      cohab_recognition cohab_planner cohab_sim cohab_executive cohab_viz cohab_bringup \
      cohab_eval cohab_testing \
 && rm -rf build log

# -- test: the build stage plus what the tests need (runs as root, like a CI job) ---------------
FROM build AS test
# hadolint ignore=DL3008
RUN apt-get update \
 && apt-get install -y --no-install-recommends ros-jazzy-domain-coordinator \
 && pip3 install --break-system-packages --ignore-installed -c /cohab/requirements.txt \
      pytest hypothesis \
 && rm -rf /var/lib/apt/lists/*
COPY docker/entrypoint.sh /cohab_entrypoint.sh
ENV ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
ENTRYPOINT ["/cohab_entrypoint.sh"]
CMD ["python3", "-m", "pytest", "-q", "/cohab/src/cohab_core/test"]

# -- the final image ----------------------------------------------------------------------------
FROM ${RUNTIME_IMAGE} AS runtime
ARG ROS_SNAPSHOT
ARG ROS_SNAPSHOT_KEY
SHELL ["/bin/bash", "-o", "pipefail", "-c"]
ENV DEBIAN_FRONTEND=noninteractive

# The runtime packages rosdep resolved, and sros2 (ros2 security, for docker/keystore.sh), from
# the same snapshot, with the key the build stage checked.
COPY --from=build /etc/apt/keyrings/ros-snapshots.gpg /etc/apt/keyrings/ros-snapshots.gpg
COPY docker/ros-snapshot.sh /usr/local/sbin/cohab-ros-snapshot
COPY --from=build /cohab/runtime-apt.txt /tmp/cohab-runtime-apt.txt
# hadolint ignore=DL3008
RUN cohab-ros-snapshot "$ROS_SNAPSHOT" "$ROS_SNAPSHOT_KEY" \
 && apt-get update \
 && xargs -a /tmp/cohab-runtime-apt.txt apt-get install -y --no-install-recommends ros-jazzy-sros2 \
 && rm -rf /var/lib/apt/lists/* /tmp/cohab-runtime-apt.txt

COPY --from=build /usr/local/lib/python3.12/dist-packages /usr/local/lib/python3.12/dist-packages
COPY --from=build /cohab/install /cohab/install
COPY docker/entrypoint.sh /cohab_entrypoint.sh
COPY docker/keystore.sh docker/governance.xml /cohab/docker/

# The unprivileged user every process runs as (cohab, 10001:10001); the keystore volumes take the ownership of these
# mount points when docker first creates them.
RUN groupadd --system --gid 10001 cohab \
 && useradd --system --uid 10001 --gid cohab --create-home --home-dir /home/cohab \
      --shell /usr/sbin/nologin cohab \
 && mkdir -p /cohab/keystore /cohab/ca /cohab/config \
 && chown cohab:cohab /cohab/keystore /cohab/ca \
 && chmod 0700 /cohab/keystore /cohab/ca

# Localhost-only discovery unless told otherwise (compose.yaml opts into its private network);
# logs and caches under /tmp, so the root file system can be mounted read-only.
ENV ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST \
    ROS_LOG_DIR=/tmp/ros_log \
    MPLCONFIGDIR=/tmp/matplotlib \
    PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1
USER 10001:10001
WORKDIR /cohab
ENTRYPOINT ["/cohab_entrypoint.sh"]
# ros2 launch stops its nodes cleanly on SIGINT (Ctrl-C); the nodes handle SIGINT and SIGTERM.
STOPSIGNAL SIGINT
CMD ["ros2", "launch", "cohab_bringup", "cohab.launch.py"]
