# se3 tuned for condition 'none' at effort budget 3.175x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.215367, 0.215367, 9.88706]
    se3_kr: [0.592218, 0.592218, 1.24366]
    se3_kv: [2.44, 2.44, 21.3516]
    se3_kw: [0.139741, 0.139741, 0.293455]
    se3_kx: [2.14227, 2.14227, 30.8124]
