# eso_mpc tuned for condition 'drag' at effort budget 1.26x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 50.0
    eso_enabled: true
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "eso_mpc"
    position_eso_bandwidth: 29.4562
    q_attitude: [10.0, 0.168173, 10.0, 0.168173, 50.0, 0.168173]
    q_xy: [70.0, 29.1122, 5.0, 70.0, 18.1951, 3.0]
    q_z: [25.0, 2.39795, 2.0]
    r_attitude: [0.00139436, 0.00139436, 0.00139436]
    r_xy: [64.2675, 64.2675]
    r_z: 0.126761
    rotor_drag_coefficient: 0.000347
