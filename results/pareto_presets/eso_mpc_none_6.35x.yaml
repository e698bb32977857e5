# eso_mpc tuned for condition 'none' at effort budget 6.35x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 11.8845
    eso_enabled: true
    position_controller: "eso_mpc"
    position_eso_bandwidth: 50.0
    q_attitude: [10.0, 0.0446146, 10.0, 0.0446146, 50.0, 0.0446146]
    q_xy: [70.0, 4.07846, 5.0, 70.0, 2.54904, 3.0]
    q_z: [25.0, 0.545627, 2.0]
    r_attitude: [0.000187456, 0.000187456, 0.000187456]
    r_xy: [8.41901, 8.41901]
    r_z: 0.00101669
