# indi tuned for condition 'drag' at effort budget 1.587x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [61.1969, 61.1969, 1.95493]
    indi_k_rate: [17.5892, 17.5892, 19.0454]
    indi_kd_pos: [3.18407, 3.18407, 7.07746]
    indi_kp_pos: [2.53458, 2.53458, 8.87249]
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "indi"
    rotor_drag_coefficient: 0.000347
