# mpc_no_eso tuned for condition 'none' at effort budget 0.3969x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    position_controller: "eso_mpc"
    q_attitude: [10.0, 0.0207981, 10.0, 0.0207981, 50.0, 0.0207981]
    q_xy: [70.0, 9.72285, 5.0, 70.0, 6.07678, 3.0]
    q_z: [25.0, 19.3504, 2.0]
    r_attitude: [0.000843612, 0.000843612, 0.000843612]
    r_xy: [4645.49, 4645.49]
    r_z: 1.50646
