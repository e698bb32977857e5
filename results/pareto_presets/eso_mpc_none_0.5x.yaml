# eso_mpc tuned for condition 'none' at effort budget 0.5x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 2.30473
    eso_enabled: true
    position_controller: "eso_mpc"
    position_eso_bandwidth: 13.6735
    q_attitude: [10.0, 0.0553486, 10.0, 0.0553486, 50.0, 0.0553486]
    q_xy: [70.0, 0.276651, 5.0, 70.0, 0.172907, 3.0]
    q_z: [25.0, 0.151568, 2.0]
    r_attitude: [5.35568e-06, 5.35568e-06, 5.35568e-06]
    r_xy: [663.443, 663.443]
    r_z: 49.758
