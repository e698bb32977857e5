# indi tuned for condition 'drag' at effort budget 1.26x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [85.7826, 85.7826, 1.71207]
    indi_k_rate: [28.5442, 28.5442, 28.5203]
    indi_kd_pos: [2.27564, 2.27564, 8.91694]
    indi_kp_pos: [1.29463, 1.29463, 7.76204]
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "indi"
    rotor_drag_coefficient: 0.000347
