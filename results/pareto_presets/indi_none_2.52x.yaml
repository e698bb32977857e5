# indi tuned for condition 'none' at effort budget 2.52x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [133.314, 133.314, 1.81874]
    indi_k_rate: [26.8558, 26.8558, 20.8416]
    indi_kd_pos: [4.38176, 4.38176, 29.9204]
    indi_kp_pos: [4.79996, 4.79996, 33.8231]
    position_controller: "indi"
