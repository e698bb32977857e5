# se3 tuned for condition 'none' at effort budget 2x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.338098, 0.338098, 3.56156]
    se3_kr: [1.69759, 1.69759, 3.56493]
    se3_kv: [4.53136, 4.53136, 22.8937]
    se3_kw: [0.176586, 0.176586, 0.370831]
    se3_kx: [4.98467, 4.98467, 20.9297]
