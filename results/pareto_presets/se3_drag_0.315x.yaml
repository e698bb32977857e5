# se3 tuned for condition 'drag' at effort budget 0.315x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "se3"
    rotor_drag_coefficient: 0.000347
    se3_ki: [0.00196305, 0.00196305, 0.00542564]
    se3_kr: [0.047018, 0.047018, 0.0987378]
    se3_kv: [0.307317, 0.307317, 0.435436]
    se3_kw: [0.114878, 0.114878, 0.241243]
    se3_kx: [0.0425422, 0.0425422, 0.0846072]
