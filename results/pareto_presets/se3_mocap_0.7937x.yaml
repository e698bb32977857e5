# se3 tuned for condition 'mocap' at effort budget 0.7937x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.0850642, 0.0850642, 0.478186]
    se3_kr: [0.268664, 0.268664, 0.564194]
    se3_kv: [1.99255, 1.99255, 2.22952]
    se3_kw: [0.0839629, 0.0839629, 0.176322]
    se3_kx: [1.40527, 1.40527, 2.00821]
    sensor_attitude_noise: 0.0034
    sensor_latency_steps: 0
    sensor_model: "noisy"
    sensor_position_noise: 0.001
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.14
