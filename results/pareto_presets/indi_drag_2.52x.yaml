# indi tuned for condition 'drag' at effort budget 2.52x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [186.148, 186.148, 1.13958]
    indi_k_rate: [34.572, 34.572, 20.1002]
    indi_kd_pos: [4.44799, 4.44799, 9.89941]
    indi_kp_pos: [4.94615, 4.94615, 8.40278]
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "indi"
    rotor_drag_coefficient: 0.000347
