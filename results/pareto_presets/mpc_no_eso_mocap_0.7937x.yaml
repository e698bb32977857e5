# mpc_no_eso tuned for condition 'mocap' at effort budget 0.7937x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    position_controller: "eso_mpc"
    q_attitude: [10.0, 0.263232, 10.0, 0.263232, 50.0, 0.263232]
    q_xy: [70.0, 5.86748, 5.0, 70.0, 3.66717, 3.0]
    q_z: [25.0, 0.378089, 2.0]
    r_attitude: [0.000291437, 0.000291437, 0.000291437]
    r_xy: [30.7333, 30.7333]
    r_z: 0.0284374
    sensor_attitude_noise: 0.0034
    sensor_latency_steps: 0
    sensor_model: "noisy"
    sensor_position_noise: 0.001
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.14
