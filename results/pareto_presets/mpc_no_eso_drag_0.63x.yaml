# mpc_no_eso tuned for condition 'drag' at effort budget 0.63x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "eso_mpc"
    q_attitude: [10.0, 0.0193571, 10.0, 0.0193571, 50.0, 0.0193571]
    q_xy: [70.0, 0.199183, 5.0, 70.0, 0.12449, 3.0]
    q_z: [25.0, 0.382465, 2.0]
    r_attitude: [3.51807e-05, 3.51807e-05, 3.51807e-05]
    r_xy: [84.2408, 84.2408]
    r_z: 0.810286
    rotor_drag_coefficient: 0.000347
