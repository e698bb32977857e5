# indi tuned for condition 'none' at effort budget 5.04x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [118.357, 118.357, 5.74413]
    indi_k_rate: [23.2505, 23.2505, 26.044]
    indi_kd_pos: [5.01855, 5.01855, 31.8142]
    indi_kp_pos: [6.29646, 6.29646, 54.4254]
    position_controller: "indi"
