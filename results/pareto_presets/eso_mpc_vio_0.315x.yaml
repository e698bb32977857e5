# eso_mpc tuned for condition 'vio' at effort budget 0.315x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 2.1069
    eso_enabled: true
    position_controller: "eso_mpc"
    position_eso_bandwidth: 2.12451
    q_attitude: [10.0, 0.024132, 10.0, 0.024132, 50.0, 0.024132]
    q_xy: [70.0, 2.07164, 5.0, 70.0, 1.29477, 3.0]
    q_z: [25.0, 0.0277707, 2.0]
    r_attitude: [0.000310985, 0.000310985, 0.000310985]
    r_xy: [11.0174, 11.0174]
    r_z: 0.0154329
    sensor_attitude_noise: 0.0082
    sensor_latency_scope: "translation"
    sensor_latency_steps: 5
    sensor_model: "noisy"
    sensor_position_noise: 0.05
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.05
