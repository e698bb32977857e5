# mpc_no_eso tuned for condition 'none' at effort budget 0.5x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    position_controller: "eso_mpc"
    q_attitude: [10.0, 0.233412, 10.0, 0.233412, 50.0, 0.233412]
    q_xy: [70.0, 164.866, 5.0, 70.0, 103.042, 3.0]
    q_z: [25.0, 7.07681, 2.0]
    r_attitude: [0.000436877, 0.000436877, 0.000436877]
    r_xy: [2369.04, 2369.04]
    r_z: 0.714846
