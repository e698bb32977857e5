# se3 tuned for condition 'drag' at effort budget 2.52x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "se3"
    rotor_drag_coefficient: 0.000347
    se3_ki: [2.75056, 2.75056, 2.10906]
    se3_kr: [0.651937, 0.651937, 1.36907]
    se3_kv: [3.72372, 3.72372, 19.5387]
    se3_kw: [0.10276, 0.10276, 0.215796]
    se3_kx: [5.73799, 5.73799, 12.8741]
