# Tuned gains of the 'indi' baseline (both loops 'indi', no observer compensation),
# as quad-sweep flies it (quad_bringup.study_grid.CONTROLLER_PRESETS).  Generated;
# re-tune rather than edit.  Tuning command line (deterministic; run under nice -n 10
# here):
#   .venv/bin/python scripts/tune_baselines.py run --law indi --jobs 2
# Method and result: docs/baseline_tuning.md.  Lowest mean RMSE over [5, 40] s on the
# paper scenario, (W20 m/s, wind seed) = (0, 101), (5, 101), (5, 102), with each run's
# force and moment effort at most the ESO-MPC's on the same run; closed-loop poles
# (rad/s): z 0.9759, 5.045; xy 1.243, 1.884; attitude 23.95, 28.58; yaw 9.254, 11.4.
# Use after a scenario: --params-file paper.yaml
#   --params-file presets/controller_indi.yaml
/**:
  ros__parameters:
    position_controller: indi
    attitude_controller: indi
    eso_enabled: false
    indi_k_att: [684.508, 684.508, 105.461]
    indi_k_rate: [52.5311, 52.5311, 20.6504]
    indi_kd_pos: [3.12706, 3.12706, 6.02082]
    indi_kp_pos: [2.34216, 2.34216, 4.9234]
