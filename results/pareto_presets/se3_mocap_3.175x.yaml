# se3 tuned for condition 'mocap' at effort budget 3.175x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.499841, 0.499841, 6.44745]
    se3_kr: [0.564578, 0.564578, 1.18561]
    se3_kv: [4.27294, 4.27294, 4.71318]
    se3_kw: [0.100284, 0.100284, 0.210597]
    se3_kx: [6.34262, 6.34262, 9.7183]
    sensor_attitude_noise: 0.0034
    sensor_latency_steps: 0
    sensor_model: "noisy"
    sensor_position_noise: 0.001
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.14
