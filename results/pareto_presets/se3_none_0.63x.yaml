# se3 tuned for condition 'none' at effort budget 0.63x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.00291592, 0.00291592, 0.0135013]
    se3_kr: [0.0568613, 0.0568613, 0.119409]
    se3_kv: [0.350645, 0.350645, 2.22149]
    se3_kw: [0.121895, 0.121895, 0.25598]
    se3_kx: [0.0553837, 0.0553837, 0.34625]
