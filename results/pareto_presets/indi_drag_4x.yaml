# indi tuned for condition 'drag' at effort budget 4x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [286.498, 286.498, 5.96926]
    indi_k_rate: [35.7184, 35.7184, 17.4872]
    indi_kd_pos: [6.47836, 6.47836, 8.29743]
    indi_kp_pos: [9.82814, 9.82814, 12.3422]
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "indi"
    rotor_drag_coefficient: 0.000347
