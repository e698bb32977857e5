# se3 tuned for condition 'none' at effort budget 4x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.487417, 0.487417, 17.3705]
    se3_kr: [0.990063, 0.990063, 2.07913]
    se3_kv: [4.1347, 4.1347, 23.5211]
    se3_kw: [0.153002, 0.153002, 0.321304]
    se3_kx: [5.95143, 5.95143, 40.2107]
