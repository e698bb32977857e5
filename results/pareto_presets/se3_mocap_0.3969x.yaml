# se3 tuned for condition 'mocap' at effort budget 0.3969x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.0274954, 0.0274954, 0.112536]
    se3_kr: [0.0949675, 0.0949675, 0.199432]
    se3_kv: [0.831617, 0.831617, 1.28153]
    se3_kw: [0.0526974, 0.0526974, 0.110665]
    se3_kx: [0.282821, 0.282821, 0.692815]
    sensor_attitude_noise: 0.0034
    sensor_latency_steps: 0
    sensor_model: "noisy"
    sensor_position_noise: 0.001
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.14
