# eso_mpc tuned for condition 'vio' at effort budget 6.35x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 2.0
    eso_enabled: true
    position_controller: "eso_mpc"
    position_eso_bandwidth: 2.44628
    q_attitude: [10.0, 0.0185719, 10.0, 0.0185719, 50.0, 0.0185719]
    q_xy: [70.0, 1.6611, 5.0, 70.0, 1.03819, 3.0]
    q_z: [25.0, 0.0299305, 2.0]
    r_attitude: [0.000198255, 0.000198255, 0.000198255]
    r_xy: [9.45031, 9.45031]
    r_z: 0.0102742
    sensor_attitude_noise: 0.0082
    sensor_latency_scope: "translation"
    sensor_latency_steps: 5
    sensor_model: "noisy"
    sensor_position_noise: 0.05
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.05
