# mpc_no_eso tuned for condition 'drag' at effort budget 0.7937x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "eso_mpc"
    q_attitude: [10.0, 0.00551748, 10.0, 0.00551748, 50.0, 0.00551748]
    q_xy: [70.0, 11.5547, 5.0, 70.0, 7.22168, 3.0]
    q_z: [25.0, 56.8835, 2.0]
    r_attitude: [0.0010454, 0.0010454, 0.0010454]
    r_xy: [55.2997, 55.2997]
    r_z: 0.228966
    rotor_drag_coefficient: 0.000347
