# indi tuned for condition 'mocap' at effort budget 6.35x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [130.773, 130.773, 0.0324281]
    indi_k_rate: [33.4116, 33.4116, 0.361359]
    indi_kd_pos: [3.01834, 3.01834, 3.91707]
    indi_kp_pos: [2.2776, 2.2776, 3.73117]
    position_controller: "indi"
    sensor_attitude_noise: 0.0034
    sensor_latency_steps: 0
    sensor_model: "noisy"
    sensor_position_noise: 0.001
    sensor_rate_noise: 0.00087
    sensor_velocity_noise: 0.14
