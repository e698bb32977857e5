# eso_mpc tuned for condition 'drag' at effort budget 5.04x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 4.99651
    eso_enabled: true
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "eso_mpc"
    position_eso_bandwidth: 31.9658
    q_attitude: [10.0, 0.0222394, 10.0, 0.0222394, 50.0, 0.0222394]
    q_xy: [70.0, 2.23805, 5.0, 70.0, 1.39878, 3.0]
    q_z: [25.0, 2.02953, 2.0]
    r_attitude: [0.000120219, 0.000120219, 0.000120219]
    r_xy: [1.93196, 1.93196]
    r_z: 0.00145617
    rotor_drag_coefficient: 0.000347
