# se3 tuned for condition 'none' at effort budget 0.315x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.00124872, 0.00124872, 0.00246983]
    se3_kr: [0.0357305, 0.0357305, 0.075034]
    se3_kv: [0.2643, 0.2643, 0.829961]
    se3_kw: [0.101469, 0.101469, 0.213084]
    se3_kx: [0.031466, 0.031466, 0.0884777]
