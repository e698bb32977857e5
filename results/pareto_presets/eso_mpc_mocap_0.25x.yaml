# eso_mpc tuned for condition 'mocap' at effort budget 0.25x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 5.34417
    eso_enabled: true
    position_controller: "eso_mpc"
    position_eso_bandwidth: 2.43456
    q_attitude: [10.0, 1.0079, 10.0, 1.0079, 50.0, 1.0079]
    q_xy: [70.0, 800.0, 5.0, 70.0, 500.0, 3.0]
    q_z: [25.0, 9.8689, 2.0]
    r_attitude: [0.000101795, 0.000101795, 0.000101795]
    r_xy: [12208.4, 12208.4]
    r_z: 5.19139
    sensor_attitude_noise: 0.0034
    sensor_latency_steps: 0
    sensor_model: "noisy"
    sensor_position_noise: 0.001
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.14
