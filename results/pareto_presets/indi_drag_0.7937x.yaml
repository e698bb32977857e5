# indi tuned for condition 'drag' at effort budget 0.7937x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [0.239992, 0.239992, 13.4519]
    indi_k_rate: [0.993986, 0.993986, 7.59741]
    indi_kd_pos: [0.275509, 0.275509, 0.157061]
    indi_kp_pos: [0.0189763, 0.0189763, 0.00591506]
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "indi"
    rotor_drag_coefficient: 0.000347
