# se3 tuned for condition 'none' at effort budget 0.25x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    position_controller: "se3"
    se3_ki: [0.00180687, 0.00180687, 0.00523878]
    se3_kr: [0.0306534, 0.0306534, 0.0643722]
    se3_kv: [0.305137, 0.305137, 0.443037]
    se3_kw: [0.0673632, 0.0673632, 0.141463]
    se3_kx: [0.0411752, 0.0411752, 0.0850384]
