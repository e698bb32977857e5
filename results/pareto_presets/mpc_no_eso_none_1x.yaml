# mpc_no_eso tuned for condition 'none' at effort budget 1x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    position_controller: "eso_mpc"
    q_attitude: [10.0, 2.81999, 10.0, 2.81999, 50.0, 2.81999]
    q_xy: [70.0, 599.257, 5.0, 70.0, 374.535, 3.0]
    q_z: [25.0, 6.70609, 2.0]
    r_attitude: [0.00100541, 0.00100541, 0.00100541]
    r_xy: [873.437, 873.437]
    r_z: 0.00406625
