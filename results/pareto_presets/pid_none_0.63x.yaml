# pid tuned for condition 'none' at effort budget 0.63x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "pid"
    eso_enabled: false
    pid_gains_attitude: [2.4879, 10.5397, 0.0]
    pid_gains_xy: [0.0194551, 0.241589, 0.000522237]
    pid_gains_z: [0.403094, 3.48876, 0.011597]
    position_controller: "pid"
