# indi tuned for condition 'vio' at effort budget 0.25x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [88.1894, 88.1894, 75.9181]
    indi_k_rate: [20.2504, 20.2504, 23.6683]
    indi_kd_pos: [2.91261, 2.91261, 2.79335]
    indi_kp_pos: [1.68929, 1.68929, 1.94947]
    position_controller: "indi"
    sensor_attitude_noise: 0.0082
    sensor_latency_scope: "translation"
    sensor_latency_steps: 5
    sensor_model: "noisy"
    sensor_position_noise: 0.05
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.05
