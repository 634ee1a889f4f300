# The narrow-space experiment with one of each scenario fault of the fault campaign (issue 17), at
# fixed times, as a template for scripts/soak (which injects one fault per run at a random time).
# Every fault raises a SimEvent FAULT_INJECTED at its start and at its end (body_a = robot,
# body_b = type, value = duration). Expected outcomes: src/trolley_sim/README.md, "Faults".
#   roslaunch launch/sim.launch scenario_file:=$PWD/config/scenarios/faults/narrow_space_faults.yaml ...
scenario:
  name: narrow_space_faults
  map: narrow_space.yaml
  trolley_count: 5
  seed: 2
  duration: 90.0
  start: {x: 2.5, y: 2.2, yaw: 0.0}
  goal: {x: 25.5, y: 2.2, yaw: 0.0}
  speed_limits: {leader_v_max: 0.6, follower_v_max: 0.7, w_max: 1.0, a_max: 0.5, alpha_max: 1.0}
  people:
    - {count: 1, speed: 0.8, speed_sigma: 0.0, loop: false, start_time: 5.0, route: [[7.6, 3.75], [7.6, 0.65]]}
  faults:
    # time: sim seconds since the start; duration [s] (0 = to the end of the run)
    - {type: localization_dropout, robot: leader, time: 10.0, duration: 2.0}    # localization silent 2 s
    - {type: localization_jump, robot: follower, time: 20.0, duration: 2.0, dx: 0.5, dy: 0.0, dyaw: 0.0}  # jumps 0.5 m
    - {type: marker_occlusion, robot: follower, time: 30.0, duration: 3.0}      # marker unseen 3 s
    - {type: lidar_dropout, robot: leader, time: 40.0, duration: 1.0}           # LiDAR silent 1 s
    - {type: slip_burst, robot: follower, time: 50.0, duration: 2.0, factor: 5.0}  # slip x5 for 2 s
