# mpc_no_eso tuned for condition 'none' at effort budget 6.35x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    position_controller: "eso_mpc"
    q_attitude: [10.0, 0.0104595, 10.0, 0.0104595, 50.0, 0.0104595]
    q_xy: [70.0, 4.27352, 5.0, 70.0, 2.67095, 3.0]
    q_z: [25.0, 0.841659, 2.0]
    r_attitude: [0.00104634, 0.00104634, 0.00104634]
    r_xy: [7.01641, 7.01641]
    r_z: 5.00282e-05
