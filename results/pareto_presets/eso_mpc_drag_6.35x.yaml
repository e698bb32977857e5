# eso_mpc tuned for condition 'drag' at effort budget 6.35x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 12.4781
    eso_enabled: true
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "eso_mpc"
    position_eso_bandwidth: 33.9734
    q_attitude: [10.0, 0.0413621, 10.0, 0.0413621, 50.0, 0.0413621]
    q_xy: [70.0, 2.4478, 5.0, 70.0, 1.52988, 3.0]
    q_z: [25.0, 1.05357, 2.0]
    r_attitude: [5.6744e-05, 5.6744e-05, 5.6744e-05]
    r_xy: [1.41139, 1.41139]
    r_z: 0.000970618
    rotor_drag_coefficient: 0.000347
