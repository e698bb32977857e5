# se3 tuned for condition 'drag' at effort budget 1x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "se3"
    rotor_drag_coefficient: 0.000347
    se3_ki: [0.206337, 0.206337, 0.5431]
    se3_kr: [0.282473, 0.282473, 0.593192]
    se3_kv: [1.86248, 1.86248, 4.3333]
    se3_kw: [0.0954587, 0.0954587, 0.200463]
    se3_kx: [1.34263, 1.34263, 2.98606]
