# mpc_no_eso tuned for condition 'none' at effort budget 4x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    position_controller: "eso_mpc"
    q_attitude: [10.0, 0.0122267, 10.0, 0.0122267, 50.0, 0.0122267]
    q_xy: [70.0, 4.56148, 5.0, 70.0, 2.85092, 3.0]
    q_z: [25.0, 1.53817, 2.0]
    r_attitude: [0.00147193, 0.00147193, 0.00147193]
    r_xy: [8.35066, 8.35066]
    r_z: 5.36101e-05
