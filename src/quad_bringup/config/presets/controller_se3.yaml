# Tuned gains of the 'se3' baseline (both loops 'se3', no observer compensation),
# as quad-sweep flies it (quad_bringup.study_grid.CONTROLLER_PRESETS).  Generated;
# re-tune rather than edit.  Tuning command line (deterministic; run under nice -n 10
# here):
#   .venv/bin/python scripts/tune_baselines.py run --law se3 --jobs 2
# Method and result: docs/baseline_tuning.md.  Lowest mean RMSE over [5, 40] s on the
# paper scenario, (W20 m/s, wind seed) = (0, 101), (5, 101), (5, 102), with each run's
# force and moment effort at most the ESO-MPC's on the same run; closed-loop poles
# (rad/s): z 0.2194, 0.22, 20.35; xy 0.908, 0.9162, 0.9224; attitude 20.52, 20.54.
# Use after a scenario: --params-file paper.yaml
#   --params-file presets/controller_se3.yaml
/**:
  ros__parameters:
    position_controller: se3
    attitude_controller: se3
    eso_enabled: false
    se3_ki: [0.567851, 0.567851, 0.727132]
    se3_kr: [1.68613, 1.68613, 3.54086]
    se3_kv: [2.0325, 2.0325, 15.3855]
    se3_kw: [0.16425, 0.16425, 0.344925]
    se3_kx: [1.86079, 1.86079, 6.65413]
