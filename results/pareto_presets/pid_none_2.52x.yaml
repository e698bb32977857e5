# pid tuned for condition 'none' at effort budget 2.52x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "pid"
    eso_enabled: false
    pid_gains_attitude: [165.382, 31.6917, 0.0]
    pid_gains_xy: [5.69585, 4.59085, 0.959141]
    pid_gains_z: [27.1946, 17.6078, 10.5699]
    position_controller: "pid"
