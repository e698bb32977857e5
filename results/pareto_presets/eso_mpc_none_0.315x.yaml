# eso_mpc tuned for condition 'none' at effort budget 0.315x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 7.59919
    eso_enabled: true
    position_controller: "eso_mpc"
    position_eso_bandwidth: 5.61864
    q_attitude: [10.0, 6.5203, 10.0, 6.5203, 50.0, 6.5203]
    q_xy: [70.0, 0.112356, 5.0, 70.0, 0.0702222, 3.0]
    q_z: [25.0, 0.0726534, 2.0]
    r_attitude: [0.0177513, 0.0177513, 0.0177513]
    r_xy: [10154.4, 10154.4]
    r_z: 50.0
