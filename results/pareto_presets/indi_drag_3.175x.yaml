# indi tuned for condition 'drag' at effort budget 3.175x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [234.295, 234.295, 0.859992]
    indi_k_rate: [37.1209, 37.1209, 17.2498]
    indi_kd_pos: [5.37536, 5.37536, 8.42098]
    indi_kp_pos: [7.22363, 7.22363, 9.41006]
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "indi"
    rotor_drag_coefficient: 0.000347
