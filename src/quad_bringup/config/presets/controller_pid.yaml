# Tuned gains of the 'pid' baseline (both loops 'pid', no observer compensation),
# as quad-sweep flies it (quad_bringup.study_grid.CONTROLLER_PRESETS).  Generated;
# re-tune rather than edit.  Tuning command line (deterministic; run under nice -n 10
# here):
#   .venv/bin/python scripts/tune_baselines.py run --law pid --jobs 2
# Method and result: docs/baseline_tuning.md.  Lowest mean RMSE over [5, 40] s on the
# paper scenario, (W20 m/s, wind seed) = (0, 101), (5, 101), (5, 102), with each run's
# force and moment effort at most the ESO-MPC's on the same run; closed-loop poles
# (rad/s): z 0.2473, 0.2596, 14.77; xy 0.5642, 0.5685, 0.5773; attitude 28.73, 30.
# Use after a scenario: --params-file paper.yaml
#   --params-file presets/controller_pid.yaml
/**:
  ros__parameters:
    position_controller: pid
    attitude_controller: pid
    eso_enabled: false
    pid_gains_attitude: [861.959, 58.732, 0.0]
    pid_gains_xy: [0.974559, 1.70992, 0.18514]
    pid_gains_z: [7.54958, 15.2757, 0.947908]
