# se3 tuned for condition 'none' at effort budget 1.587x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.299179, 0.299179, 2.27495]
    se3_kr: [0.449716, 0.449716, 0.944403]
    se3_kv: [2.38767, 2.38767, 22.7477]
    se3_kw: [0.105676, 0.105676, 0.221919]
    se3_kx: [2.07447, 2.07447, 16.5061]
