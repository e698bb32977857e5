# se3 tuned for condition 'none' at effort budget 6.35x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.485878, 0.485878, 40.1502]
    se3_kr: [0.734719, 0.734719, 1.54291]
    se3_kv: [3.13716, 3.13716, 24.259]
    se3_kw: [0.144491, 0.144491, 0.30343]
    se3_kx: [3.55841, 3.55841, 63.1077]
