# se3 tuned for condition 'none' at effort budget 2.52x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.167581, 0.167581, 7.14506]
    se3_kr: [0.691784, 0.691784, 1.45275]
    se3_kv: [2.42705, 2.42705, 21.5511]
    se3_kw: [0.137959, 0.137959, 0.289714]
    se3_kx: [1.96009, 1.96009, 24.9437]
