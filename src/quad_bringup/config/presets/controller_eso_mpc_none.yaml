# eso_mpc tuned for condition 'none' at effort budget 1x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 32.2789
    eso_enabled: true
    position_controller: "eso_mpc"
    position_eso_bandwidth: 27.4533
    q_attitude: [10.0, 0.186954, 10.0, 0.186954, 50.0, 0.186954]
    q_xy: [70.0, 7.52049, 5.0, 70.0, 4.70031, 3.0]
    q_z: [25.0, 1.62104, 2.0]
    r_attitude: [0.00134571, 0.00134571, 0.00134571]
    r_xy: [16.4865, 16.4865]
    r_z: 0.0348748
