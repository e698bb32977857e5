# eso_mpc tuned for condition 'drag' at effort budget 0.7937x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 10.0944
    eso_enabled: true
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "eso_mpc"
    position_eso_bandwidth: 39.8237
    q_attitude: [10.0, 0.00632464, 10.0, 0.00632464, 50.0, 0.00632464]
    q_xy: [70.0, 0.335726, 5.0, 70.0, 0.209829, 3.0]
    q_z: [25.0, 3.58722, 2.0]
    r_attitude: [0.0189872, 0.0189872, 0.0189872]
    r_xy: [3938.73, 3938.73]
    r_z: 50.0
    rotor_drag_coefficient: 0.000347
