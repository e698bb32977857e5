# eso_mpc tuned for condition 'none' at effort budget 1.26x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 50.0
    eso_enabled: true
    position_controller: "eso_mpc"
    position_eso_bandwidth: 50.0
    q_attitude: [10.0, 0.200786, 10.0, 0.200786, 50.0, 0.200786]
    q_xy: [70.0, 10.8298, 5.0, 70.0, 6.7686, 3.0]
    q_z: [25.0, 0.950836, 2.0]
    r_attitude: [0.0008262, 0.0008262, 0.0008262]
    r_xy: [45.0348, 45.0348]
    r_z: 0.0187372
