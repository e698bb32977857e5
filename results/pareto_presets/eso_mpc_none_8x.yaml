# eso_mpc tuned for condition 'none' at effort budget 8x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 6.74695
    eso_enabled: true
    position_controller: "eso_mpc"
    position_eso_bandwidth: 49.9348
    q_attitude: [10.0, 0.0555813, 10.0, 0.0555813, 50.0, 0.0555813]
    q_xy: [70.0, 1.80159, 5.0, 70.0, 1.126, 3.0]
    q_z: [25.0, 0.351, 2.0]
    r_attitude: [2.72681e-05, 2.72681e-05, 2.72681e-05]
    r_xy: [1.24304, 1.24304]
    r_z: 0.0010499
