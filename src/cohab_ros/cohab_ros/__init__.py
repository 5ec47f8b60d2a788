"""cohab_ros: node-side helpers (lifecycle, scenario nodes, worker, QoS, params, convert)."""
