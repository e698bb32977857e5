# se3 tuned for condition 'drag' at effort budget 4x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "se3"
    rotor_drag_coefficient: 0.000347
    se3_ki: [8.47757, 8.47757, 1.79218]
    se3_kr: [2.09305, 2.09305, 4.39541]
    se3_kv: [5.90729, 5.90729, 8.76944]
    se3_kw: [0.1865, 0.1865, 0.391651]
    se3_kx: [13.2167, 13.2167, 23.4525]
