# mpc_no_eso tuned for condition 'mocap' at effort budget 3.175x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    position_controller: "eso_mpc"
    q_attitude: [10.0, 0.272167, 10.0, 0.272167, 50.0, 0.272167]
    q_xy: [70.0, 5.62083, 5.0, 70.0, 3.51302, 3.0]
    q_z: [25.0, 0.404333, 2.0]
    r_attitude: [0.000456694, 0.000456694, 0.000456694]
    r_xy: [11.5612, 11.5612]
    r_z: 0.0109055
    sensor_attitude_noise: 0.0034
    sensor_latency_steps: 0
    sensor_model: "noisy"
    sensor_position_noise: 0.001
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.14
