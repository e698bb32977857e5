# pid tuned for condition 'drag' at effort budget 1.587x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "pid"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    pid_gains_attitude: [117.183, 27.2659, 0.0]
    pid_gains_xy: [4.25963, 3.67297, 1.58583]
    pid_gains_z: [7.54457, 5.26367, 2.89846]
    position_controller: "pid"
    rotor_drag_coefficient: 0.000347
