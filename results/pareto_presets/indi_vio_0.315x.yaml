# indi tuned for condition 'vio' at effort budget 0.315x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [113.856, 113.856, 77.9428]
    indi_k_rate: [22.8132, 22.8132, 23.3152]
    indi_kd_pos: [3.31225, 3.31225, 2.6229]
    indi_kp_pos: [2.09927, 2.09927, 1.71952]
    position_controller: "indi"
    sensor_attitude_noise: 0.0082
    sensor_latency_scope: "translation"
    sensor_latency_steps: 5
    sensor_model: "noisy"
    sensor_position_noise: 0.05
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.05
