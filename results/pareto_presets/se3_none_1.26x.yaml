# se3 tuned for condition 'none' at effort budget 1.26x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.083909, 0.083909, 1.41919]
    se3_kr: [0.542133, 0.542133, 1.13848]
    se3_kv: [2.26577, 2.26577, 22.4927]
    se3_kw: [0.138071, 0.138071, 0.289949]
    se3_kx: [1.78962, 1.78962, 12.6501]
