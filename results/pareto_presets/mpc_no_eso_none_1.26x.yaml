# mpc_no_eso tuned for condition 'none' at effort budget 1.26x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    position_controller: "eso_mpc"
    q_attitude: [10.0, 2.66215, 10.0, 2.66215, 50.0, 2.66215]
    q_xy: [70.0, 756.792, 5.0, 70.0, 472.995, 3.0]
    q_z: [25.0, 3.45193, 2.0]
    r_attitude: [0.000766361, 0.000766361, 0.000766361]
    r_xy: [549.763, 549.763]
    r_z: 0.0031635
