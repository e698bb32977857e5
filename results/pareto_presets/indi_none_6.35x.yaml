# indi tuned for condition 'none' at effort budget 6.35x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [116.686, 116.686, 1.91903]
    indi_k_rate: [23.0854, 23.0854, 4.41902]
    indi_kd_pos: [4.9832, 4.9832, 31.3606]
    indi_kp_pos: [6.20806, 6.20806, 73.0272]
    position_controller: "indi"
