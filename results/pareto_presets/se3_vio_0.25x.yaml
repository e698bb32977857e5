# se3 tuned for condition 'vio' at effort budget 0.25x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.12408, 0.12408, 1.33475]
    se3_kr: [0.412987, 0.412987, 0.867272]
    se3_kv: [2.94309, 2.94309, 15.0574]
    se3_kw: [0.0835831, 0.0835831, 0.175524]
    se3_kx: [2.6269, 2.6269, 16.6747]
    sensor_attitude_noise: 0.0082
    sensor_latency_scope: "translation"
    sensor_latency_steps: 5
    sensor_model: "noisy"
    sensor_position_noise: 0.05
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.05
