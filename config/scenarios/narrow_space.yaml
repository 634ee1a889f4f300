# The paper's narrow-space experiment: 5 trolleys (l = 1.98 m) weave through the six obstacles
# of maps/narrow_space; three pedestrians cross the passage in the gaps between obstacles, in
# front of the assembly, once each (the paper's robots yielded 3 times).
scenario:
  name: narrow_space
  map: narrow_space.yaml
  trolley_count: 5
  seed: 2
  duration: 90.0
  start: {x: 2.5, y: 2.2, yaw: 0.0}
  goal: {x: 25.5, y: 2.2, yaw: 0.0}
  speed_limits: {leader_v_max: 0.6, follower_v_max: 0.7, w_max: 1.0, a_max: 0.5, alpha_max: 1.0}
  people:
    # Three pedestrians step into the passage from doors in the walls, each crossing once in front
    # of the assembly (one per gap it must take) and leaving through the opposite wall; start
    # times follow the assembly's expected progress (about 0.5 m/s with the yields).
    - {count: 1, speed: 0.8, speed_sigma: 0.0, loop: false, start_time: 5.0, route: [[7.6, 3.75], [7.6, 0.65]]}
    - {count: 1, speed: 0.8, speed_sigma: 0.0, loop: false, start_time: 22.0, route: [[14.0, 0.65], [14.0, 3.75]]}
    - {count: 1, speed: 0.8, speed_sigma: 0.0, loop: false, start_time: 36.0, route: [[20.4, 3.75], [20.4, 0.65]]}
  faults: []
