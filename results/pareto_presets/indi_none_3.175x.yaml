# indi tuned for condition 'none' at effort budget 3.175x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [174.782, 174.782, 1.33422]
    indi_k_rate: [35.8261, 35.8261, 17.2893]
    indi_kd_pos: [3.88405, 3.88405, 29.8407]
    indi_kp_pos: [3.77145, 3.77145, 42.1282]
    position_controller: "indi"
