# indi tuned for condition 'drag' at effort budget 1x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [69.8545, 69.8545, 2.11797]
    indi_k_rate: [29.9129, 29.9129, 23.1369]
    indi_kd_pos: [1.70212, 1.70212, 8.77191]
    indi_kp_pos: [0.724305, 0.724305, 4.42752]
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "indi"
    rotor_drag_coefficient: 0.000347
