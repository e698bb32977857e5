# indi tuned for condition 'drag' at effort budget 2x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [111.048, 111.048, 1.05085]
    indi_k_rate: [25.2762, 25.2762, 14.6229]
    indi_kd_pos: [3.7743, 3.7743, 10.5804]
    indi_kp_pos: [3.56133, 3.56133, 9.75819]
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "indi"
    rotor_drag_coefficient: 0.000347
