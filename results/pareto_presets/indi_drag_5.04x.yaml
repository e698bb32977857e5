# indi tuned for condition 'drag' at effort budget 5.04x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [446.246, 446.246, 133.959]
    indi_k_rate: [44.8379, 44.8379, 26.5299]
    indi_kd_pos: [7.97798, 7.97798, 11.3121]
    indi_kp_pos: [14.9487, 14.9487, 20.9997]
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "indi"
    rotor_drag_coefficient: 0.000347
