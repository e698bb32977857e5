# se3 tuned for condition 'mocap' at effort budget 2.52x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.568322, 0.568322, 4.05856]
    se3_kr: [0.570907, 0.570907, 1.19891]
    se3_kv: [4.48764, 4.48764, 4.12098]
    se3_kw: [0.0995336, 0.0995336, 0.20902]
    se3_kx: [6.99246, 6.99246, 7.24123]
    sensor_attitude_noise: 0.0034
    sensor_latency_steps: 0
    sensor_model: "noisy"
    sensor_position_noise: 0.001
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.14
