# eso_mpc tuned for condition 'none' at effort budget 3.175x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 11.6745
    eso_enabled: true
    position_controller: "eso_mpc"
    position_eso_bandwidth: 50.0
    q_attitude: [10.0, 0.0582861, 10.0, 0.0582861, 50.0, 0.0582861]
    q_xy: [70.0, 3.58929, 5.0, 70.0, 2.2433, 3.0]
    q_z: [25.0, 1.04014, 2.0]
    r_attitude: [0.000208602, 0.000208602, 0.000208602]
    r_xy: [6.02181, 6.02181]
    r_z: 0.00206953
