# indi tuned for condition 'none' at effort budget 2x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [50.0905, 50.0905, 2.56447]
    indi_k_rate: [14.2006, 14.2006, 13.9676]
    indi_kd_pos: [4.35432, 4.35432, 19.0982]
    indi_kp_pos: [4.74003, 4.74003, 23.4111]
    position_controller: "indi"
