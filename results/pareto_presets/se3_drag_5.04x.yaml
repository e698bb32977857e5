# se3 tuned for condition 'drag' at effort budget 5.04x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "se3"
    rotor_drag_coefficient: 0.000347
    se3_ki: [14.0927, 14.0927, 3.86596]
    se3_kr: [2.408, 2.408, 5.05681]
    se3_kv: [6.21377, 6.21377, 11.4214]
    se3_kw: [0.200267, 0.200267, 0.42056]
    se3_kx: [16.5033, 16.5033, 29.0297]
