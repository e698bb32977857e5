# se3 tuned for condition 'drag' at effort budget 2x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "se3"
    rotor_drag_coefficient: 0.000347
    se3_ki: [2.03832, 2.03832, 1.46727]
    se3_kr: [0.563728, 0.563728, 1.18383]
    se3_kv: [3.2774, 3.2774, 17.1414]
    se3_kw: [0.11276, 0.11276, 0.236796]
    se3_kx: [4.56832, 4.56832, 10.5449]
