# se3 tuned for condition 'mocap' at effort budget 6.35x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.171352, 0.171352, 14.6285]
    se3_kr: [0.537843, 0.537843, 1.12947]
    se3_kv: [2.33044, 2.33044, 6.38336]
    se3_kw: [0.0944317, 0.0944317, 0.198307]
    se3_kx: [1.75581, 1.75581, 17.2949]
    sensor_attitude_noise: 0.0034
    sensor_latency_steps: 0
    sensor_model: "noisy"
    sensor_position_noise: 0.001
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.14
