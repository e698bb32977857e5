# eso_mpc tuned for condition 'drag' at effort budget 4x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 4.48001
    eso_enabled: true
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "eso_mpc"
    position_eso_bandwidth: 37.4131
    q_attitude: [10.0, 0.0245444, 10.0, 0.0245444, 50.0, 0.0245444]
    q_xy: [70.0, 2.10833, 5.0, 70.0, 1.31771, 3.0]
    q_z: [25.0, 2.03461, 2.0]
    r_attitude: [0.000112116, 0.000112116, 0.000112116]
    r_xy: [2.1743, 2.1743]
    r_z: 0.00159443
    rotor_drag_coefficient: 0.000347
