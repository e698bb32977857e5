# mpc_no_eso tuned for condition 'drag' at effort budget 2.52x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "eso_mpc"
    q_attitude: [10.0, 0.379747, 10.0, 0.379747, 50.0, 0.379747]
    q_xy: [70.0, 5.36293, 5.0, 70.0, 3.35183, 3.0]
    q_z: [25.0, 0.534685, 2.0]
    r_attitude: [0.000556323, 0.000556323, 0.000556323]
    r_xy: [5.93457, 5.93457]
    r_z: 0.0171637
    rotor_drag_coefficient: 0.000347
