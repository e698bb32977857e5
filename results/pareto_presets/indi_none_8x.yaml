# indi tuned for condition 'none' at effort budget 8x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [121.273, 121.273, 2.29096]
    indi_k_rate: [23.7687, 23.7687, 4.11328]
    indi_kd_pos: [4.94408, 4.94408, 33.472]
    indi_kp_pos: [6.11099, 6.11099, 104.159]
    position_controller: "indi"
