# mpc_no_eso tuned for condition 'none' at effort budget 5.04x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    position_controller: "eso_mpc"
    q_attitude: [10.0, 0.0149196, 10.0, 0.0149196, 50.0, 0.0149196]
    q_xy: [70.0, 4.62722, 5.0, 70.0, 2.89201, 3.0]
    q_z: [25.0, 1.147, 2.0]
    r_attitude: [0.000709437, 0.000709437, 0.000709437]
    r_xy: [4.68184, 4.68184]
    r_z: 5.21039e-05
