# se3 tuned for condition 'mocap' at effort budget 2x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.363657, 0.363657, 3.28694]
    se3_kr: [0.32921, 0.32921, 0.691342]
    se3_kv: [3.48665, 3.48665, 3.6938]
    se3_kw: [0.0752269, 0.0752269, 0.157976]
    se3_kx: [4.26288, 4.26288, 6.06774]
    sensor_attitude_noise: 0.0034
    sensor_latency_steps: 0
    sensor_model: "noisy"
    sensor_position_noise: 0.001
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.14
