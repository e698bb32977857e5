# eso_mpc tuned for condition 'none' at effort budget 0.7937x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 2.3067
    eso_enabled: true
    position_controller: "eso_mpc"
    position_eso_bandwidth: 50.0
    q_attitude: [10.0, 0.114153, 10.0, 0.114153, 50.0, 0.114153]
    q_xy: [70.0, 9.8988, 5.0, 70.0, 6.18675, 3.0]
    q_z: [25.0, 14.6135, 2.0]
    r_attitude: [0.000339198, 0.000339198, 0.000339198]
    r_xy: [322.71, 322.71]
    r_z: 29.2297
