# se3 tuned for condition 'mocap' at effort budget 4x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.394013, 0.394013, 8.61587]
    se3_kr: [0.657429, 0.657429, 1.3806]
    se3_kv: [2.73892, 2.73892, 5.29537]
    se3_kw: [0.111823, 0.111823, 0.234828]
    se3_kx: [2.61956, 2.61956, 12.041]
    sensor_attitude_noise: 0.0034
    sensor_latency_steps: 0
    sensor_model: "noisy"
    sensor_position_noise: 0.001
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.14
