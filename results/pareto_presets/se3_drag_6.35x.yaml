# se3 tuned for condition 'drag' at effort budget 6.35x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "se3"
    rotor_drag_coefficient: 0.000347
    se3_ki: [13.3047, 13.3047, 4.4585]
    se3_kr: [2.41347, 2.41347, 5.06828]
    se3_kv: [6.17647, 6.17647, 11.7015]
    se3_kw: [0.198614, 0.198614, 0.417089]
    se3_kx: [16.0424, 16.0424, 33.7831]
