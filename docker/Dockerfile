# The stack on the official ROS 2 Jazzy image, built with colcon like any workspace. Its apt
# Fast DDS has the DDS Security plugins, and ros-jazzy-sros2 brings `ros2 security`, so
# compose.yaml runs the graph under SROS2 (the PyPI wheels of the venv build have no security).
#   docker build -f docker/Dockerfile -t auv-rnf .
#   docker compose -f docker/compose.yaml up
FROM ros:jazzy

RUN apt-get update && apt-get install -y --no-install-recommends \
        python3-numpy python3-scipy python3-yaml python3-matplotlib python3-tqdm python3-pip \
        ros-jazzy-diagnostic-msgs ros-jazzy-sensor-msgs ros-jazzy-sros2 \
    && rm -rf /var/lib/apt/lists/*
# mcap (bag writing) is not packaged by Debian; install it from PyPI beside the system Python, with
# foxglove-sdk for the live viewer; Dask's distributed, so the image can be a sweep's worker (README, "Sweeps on a cluster").
RUN pip3 install --no-cache-dir --break-system-packages "mcap>=1.2" "mcap-ros2-support>=0.5" zstandard lz4 "osqp>=1.0" foxglove-sdk "distributed>=2024.8" nfoursid

WORKDIR /ws
COPY src /ws/src
RUN . /opt/ros/jazzy/setup.sh && colcon build --merge-install --event-handlers console_direct+

COPY docker/security /ws/security
COPY docker/entrypoint.sh /entrypoint.sh
RUN chmod +x /entrypoint.sh /ws/security/keystore.sh
ENTRYPOINT ["/entrypoint.sh"]
CMD ["ros2", "run", "auv_bringup", "auv", "--help"]
