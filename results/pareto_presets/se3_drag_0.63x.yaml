# se3 tuned for condition 'drag' at effort budget 0.63x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "se3"
    rotor_drag_coefficient: 0.000347
    se3_ki: [0.0327595, 0.0327595, 0.0167997]
    se3_kr: [0.0748631, 0.0748631, 0.157213]
    se3_kv: [0.913888, 0.913888, 1.03448]
    se3_kw: [0.0365123, 0.0365123, 0.0766757]
    se3_kx: [0.33684, 0.33684, 0.320645]
