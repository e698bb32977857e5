# se3 tuned for condition 'mocap' at effort budget 1.587x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.156717, 0.156717, 1.91585]
    se3_kr: [0.580441, 0.580441, 1.21893]
    se3_kv: [2.04411, 2.04411, 3.37058]
    se3_kw: [0.133576, 0.133576, 0.28051]
    se3_kx: [1.42235, 1.42235, 4.72677]
    sensor_attitude_noise: 0.0034
    sensor_latency_steps: 0
    sensor_model: "noisy"
    sensor_position_noise: 0.001
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.14
