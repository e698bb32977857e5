# indi tuned for condition 'none' at effort budget 1.587x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [61.5682, 61.5682, 1.71961]
    indi_k_rate: [18.4187, 18.4187, 16.2247]
    indi_kd_pos: [2.92542, 2.92542, 16.5737]
    indi_kp_pos: [2.13953, 2.13953, 17.2117]
    position_controller: "indi"
