# pid tuned for condition 'vio' at effort budget 2.52x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "pid"
    eso_enabled: false
    pid_gains_attitude: [121.996, 29.704, 0.0]
    pid_gains_xy: [2.8963, 3.34396, 0.166956]
    pid_gains_z: [29.5271, 15.4128, 14.4686]
    position_controller: "pid"
    sensor_attitude_noise: 0.0082
    sensor_latency_scope: "translation"
    sensor_latency_steps: 5
    sensor_model: "noisy"
    sensor_position_noise: 0.05
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.05
