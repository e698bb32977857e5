# mpc_no_eso tuned for condition 'vio' at effort budget 8x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    position_controller: "eso_mpc"
    q_attitude: [10.0, 0.158599, 10.0, 0.158599, 50.0, 0.158599]
    q_xy: [70.0, 8.01605, 5.0, 70.0, 5.01003, 3.0]
    q_z: [25.0, 1.62468, 2.0]
    r_attitude: [0.000944861, 0.000944861, 0.000944861]
    r_xy: [16.5921, 16.5921]
    r_z: 0.00725379
    sensor_attitude_noise: 0.0082
    sensor_latency_scope: "translation"
    sensor_latency_steps: 5
    sensor_model: "noisy"
    sensor_position_noise: 0.05
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.05
