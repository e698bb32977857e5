# se3 tuned for condition 'none' at effort budget 0.3969x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.00593993, 0.00593993, 0.0045683]
    se3_kr: [0.0662538, 0.0662538, 0.139133]
    se3_kv: [0.444498, 0.444498, 0.959458]
    se3_kw: [0.112702, 0.112702, 0.236674]
    se3_kx: [0.0889991, 0.0889991, 0.130929]
