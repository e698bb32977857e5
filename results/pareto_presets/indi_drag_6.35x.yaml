# indi tuned for condition 'drag' at effort budget 6.35x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [569.501, 569.501, 85.5028]
    indi_k_rate: [48.4474, 48.4474, 21.215]
    indi_kd_pos: [9.70513, 9.70513, 19.8503]
    indi_kp_pos: [20.1761, 20.1761, 46.256]
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "indi"
    rotor_drag_coefficient: 0.000347
