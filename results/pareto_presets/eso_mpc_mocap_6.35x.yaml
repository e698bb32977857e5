# eso_mpc tuned for condition 'mocap' at effort budget 6.35x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 10.061
    eso_enabled: true
    position_controller: "eso_mpc"
    position_eso_bandwidth: 16.9028
    q_attitude: [10.0, 0.0279117, 10.0, 0.0279117, 50.0, 0.0279117]
    q_xy: [70.0, 2.00903, 5.0, 70.0, 1.25565, 3.0]
    q_z: [25.0, 0.0982236, 2.0]
    r_attitude: [0.0002781, 0.0002781, 0.0002781]
    r_xy: [7.936, 7.936]
    r_z: 0.0108362
    sensor_attitude_noise: 0.0034
    sensor_latency_steps: 0
    sensor_model: "noisy"
    sensor_position_noise: 0.001
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.14
