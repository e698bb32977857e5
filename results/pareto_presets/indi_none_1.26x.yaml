# indi tuned for condition 'none' at effort budget 1.26x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [70.3455, 70.3455, 1.70293]
    indi_k_rate: [19.6173, 19.6173, 19.4511]
    indi_kd_pos: [3.14863, 3.14863, 13.1289]
    indi_kp_pos: [2.47847, 2.47847, 11.6201]
    position_controller: "indi"
