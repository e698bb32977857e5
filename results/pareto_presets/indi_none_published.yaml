# indi tuned for condition 'none' at effort budget published of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [684.508, 684.508, 105.461]
    indi_k_rate: [52.5311, 52.5311, 20.6504]
    indi_kd_pos: [3.12706, 3.12706, 6.02082]
    indi_kp_pos: [2.34216, 2.34216, 4.9234]
    position_controller: "indi"
