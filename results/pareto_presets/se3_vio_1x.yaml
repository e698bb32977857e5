# se3 tuned for condition 'vio' at effort budget 1x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.190805, 0.190805, 1.19009]
    se3_kr: [0.857248, 0.857248, 1.80022]
    se3_kv: [3.77157, 3.77157, 14.2435]
    se3_kw: [0.120266, 0.120266, 0.25256]
    se3_kx: [3.55942, 3.55942, 14.2955]
    sensor_attitude_noise: 0.0082
    sensor_latency_scope: "translation"
    sensor_latency_steps: 5
    sensor_model: "noisy"
    sensor_position_noise: 0.05
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.05
