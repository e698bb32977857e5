# se3 tuned for condition 'drag' at effort budget 0.25x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "se3"
    rotor_drag_coefficient: 0.000347
    se3_ki: [0.00111899, 0.00111899, 0.00235967]
    se3_kr: [0.0413207, 0.0413207, 0.0867734]
    se3_kv: [0.254811, 0.254811, 0.374375]
    se3_kw: [0.121377, 0.121377, 0.254892]
    se3_kx: [0.0292471, 0.0292471, 0.0556621]
