# indi tuned for condition 'drag' at effort budget 8x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [686.57, 686.57, 113.657]
    indi_k_rate: [52.8857, 52.8857, 24.712]
    indi_kd_pos: [10.8738, 10.8738, 21.3637]
    indi_kp_pos: [24.7567, 24.7567, 50.7503]
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "indi"
    rotor_drag_coefficient: 0.000347
