# se3 tuned for condition 'drag' at effort budget 1.587x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "se3"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "se3"
    rotor_drag_coefficient: 0.000347
    se3_ki: [0.891559, 0.891559, 0.829418]
    se3_kr: [1.00447, 1.00447, 2.10938]
    se3_kv: [2.47348, 2.47348, 21.6804]
    se3_kw: [0.129266, 0.129266, 0.271458]
    se3_kx: [2.62548, 2.62548, 9.82378]
