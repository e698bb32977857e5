# se3 tuned for condition 'mocap' at effort budget 5.04x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.223125, 0.223125, 12.1055]
    se3_kr: [0.62378, 0.62378, 1.30994]
    se3_kv: [2.36351, 2.36351, 5.89788]
    se3_kw: [0.100269, 0.100269, 0.210566]
    se3_kx: [1.91227, 1.91227, 15.0276]
    sensor_attitude_noise: 0.0034
    sensor_latency_steps: 0
    sensor_model: "noisy"
    sensor_position_noise: 0.001
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.14
