# eso_mpc tuned for condition 'mocap' at effort budget 0.315x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 7.16434
    eso_enabled: true
    position_controller: "eso_mpc"
    position_eso_bandwidth: 3.51364
    q_attitude: [10.0, 1.03763, 10.0, 1.03763, 50.0, 1.03763]
    q_xy: [70.0, 433.234, 5.0, 70.0, 270.772, 3.0]
    q_z: [25.0, 13.2375, 2.0]
    r_attitude: [6.50885e-05, 6.50885e-05, 6.50885e-05]
    r_xy: [5689.55, 5689.55]
    r_z: 4.33403
    sensor_attitude_noise: 0.0034
    sensor_latency_steps: 0
    sensor_model: "noisy"
    sensor_position_noise: 0.001
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.14
