# indi tuned for condition 'none' at effort budget 0.7937x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "indi"
    eso_enabled: false
    indi_k_att: [7.95256, 7.95256, 15.8109]
    indi_k_rate: [7.74209, 7.74209, 11.4566]
    indi_kd_pos: [0.812781, 0.812781, 0.125807]
    indi_kp_pos: [0.165153, 0.165153, 0.00395675]
    position_controller: "indi"
