# se3 tuned for condition 'drag' at effort budget 3.175x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "se3"
    rotor_drag_coefficient: 0.000347
    se3_ki: [6.17867, 6.17867, 1.47752]
    se3_kr: [1.67642, 1.67642, 3.52049]
    se3_kv: [4.76546, 4.76546, 7.36815]
    se3_kw: [0.169721, 0.169721, 0.356415]
    se3_kx: [9.64974, 9.64974, 18.411]
