# indi tuned for condition 'mocap' at effort budget 5.04x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [34.5523, 34.5523, 0.00839146]
    indi_k_rate: [12.464, 12.464, 0.217752]
    indi_kd_pos: [2.77457, 2.77457, 2.04506]
    indi_kp_pos: [1.92456, 1.92456, 0.74133]
    position_controller: "indi"
    sensor_attitude_noise: 0.0034
    sensor_latency_steps: 0
    sensor_model: "noisy"
    sensor_position_noise: 0.001
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.14
