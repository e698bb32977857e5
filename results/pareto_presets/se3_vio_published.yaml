# se3 tuned for condition 'vio' at effort budget published of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.567851, 0.567851, 0.727132]
    se3_kr: [1.68613, 1.68613, 3.54086]
    se3_kv: [2.0325, 2.0325, 15.3855]
    se3_kw: [0.16425, 0.16425, 0.344925]
    se3_kx: [1.86079, 1.86079, 6.65413]
    sensor_attitude_noise: 0.0082
    sensor_latency_scope: "translation"
    sensor_latency_steps: 5
    sensor_model: "noisy"
    sensor_position_noise: 0.05
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.05
