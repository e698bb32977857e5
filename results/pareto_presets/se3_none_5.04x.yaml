# se3 tuned for condition 'none' at effort budget 5.04x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.623145, 0.623145, 26.9502]
    se3_kr: [0.711244, 0.711244, 1.49361]
    se3_kv: [4.52422, 4.52422, 23.8418]
    se3_kw: [0.114878, 0.114878, 0.241244]
    se3_kx: [7.12046, 7.12046, 50.1513]
