# eso_mpc tuned for condition 'mocap' at effort budget 0.5x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 19.4853
    eso_enabled: true
    position_controller: "eso_mpc"
    position_eso_bandwidth: 21.6717
    q_attitude: [10.0, 0.873059, 10.0, 0.873059, 50.0, 0.873059]
    q_xy: [70.0, 240.675, 5.0, 70.0, 150.422, 3.0]
    q_z: [25.0, 1.56936, 2.0]
    r_attitude: [0.00526161, 0.00526161, 0.00526161]
    r_xy: [956.71, 956.71]
    r_z: 0.688471
    sensor_attitude_noise: 0.0034
    sensor_latency_steps: 0
    sensor_model: "noisy"
    sensor_position_noise: 0.001
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.14
