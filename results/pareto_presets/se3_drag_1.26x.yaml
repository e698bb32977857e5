# se3 tuned for condition 'drag' at effort budget 1.26x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "se3"
    rotor_drag_coefficient: 0.000347
    se3_ki: [0.480512, 0.480512, 1.03205]
    se3_kr: [0.538295, 0.538295, 1.13042]
    se3_kv: [2.49389, 2.49389, 3.85539]
    se3_kw: [0.134368, 0.134368, 0.282173]
    se3_kx: [2.39769, 2.39769, 3.80948]
