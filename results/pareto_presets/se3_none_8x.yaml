# se3 tuned for condition 'none' at effort budget 8x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [1.01063, 1.01063, 58.8412]
    se3_kr: [0.817661, 0.817661, 1.71709]
    se3_kv: [4.01359, 4.01359, 24.3348]
    se3_kw: [0.135697, 0.135697, 0.284964]
    se3_kx: [5.82172, 5.82172, 74.0937]
