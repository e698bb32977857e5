# A waypoint mission (docs/missions.md): trajectory 'waypoints' after a scenario file, e.g.
# --params ros2_ws/config/paper.yaml --params ros2_ws/config/presets/mission_waypoints.yaml.
# From the paper's start [0.5, 0, 0.5] m up 1 m, over to a yawed corner, higher, and back
# down to hover at 1 m: rest-to-rest minimum-jerk legs within the limits below (the vehicle
# stops at each waypoint), about 21 s of legs in a 30 s run (the paper's wind window,
# [10, 25) s, is inside it).
/**:
  ros__parameters:
    duration: 30.0
    trajectory: waypoints
    # x, y, z (m), yaw (rad) of each waypoint, one after the other; the first is where the
    # reference starts, at rest (the vehicle's initial position here)
    waypoints: [0.5, 0.0, 0.5, 0.0,
                0.5, 0.0, 1.5, 0.0,
                1.5, 0.5, 1.5, 0.8,
                0.5, 1.0, 2.0, 0.0,
                0.5, 0.0, 1.0, 0.0]
    # 'speed': each leg takes T = max(15 d / (8 max_speed), sqrt(10 d / (sqrt(3) max_acceleration)),
    # 15 |dyaw| / (8 max_yaw_rate)); 'times' would take waypoint_times instead
    waypoint_timing: speed
    # limits of the legs (and of goals and paths sent over ROS during the run).  Gentle: the
    # vehicle could do far more (its 0.6 rad tilt limit allows about 6 m/s^2), but the paper's
    # integral error-model MPC answers a horizontal acceleration with a slow, lightly damped
    # overshoot (at 1 m/s and 1 m/s^2 this mission's RMSE is 0.34 m with the ESO-MPC, 0.014 m
    # with the INDI preset; docs/missions.md)
    max_speed: 0.5
    max_acceleration: 0.25
    max_yaw_rate: 0.5
