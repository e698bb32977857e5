# eso_mpc tuned for condition 'drag' at effort budget published of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    rotor_drag_coefficient: 0.000347
