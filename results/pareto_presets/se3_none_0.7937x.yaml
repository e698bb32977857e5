# se3 tuned for condition 'none' at effort budget 0.7937x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.0284394, 0.0284394, 0.0518615]
    se3_kr: [0.0725184, 0.0725184, 0.152289]
    se3_kv: [0.989445, 0.989445, 2.5093]
    se3_kw: [0.0465165, 0.0465165, 0.0976846]
    se3_kx: [0.374872, 0.374872, 0.935662]
