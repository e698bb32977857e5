# se3 tuned for condition 'none' at effort budget 0.5x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.00262138, 0.00262138, 0.00560343]
    se3_kr: [0.0453425, 0.0453425, 0.0952192]
    se3_kv: [0.338417, 0.338417, 1.46239]
    se3_kw: [0.100977, 0.100977, 0.212053]
    se3_kx: [0.0515884, 0.0515884, 0.183338]
