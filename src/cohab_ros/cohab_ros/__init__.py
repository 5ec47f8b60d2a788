"""cohab_ros: node-side helpers (lifecycle base, worker, QoS, parameters, message conversion)."""
