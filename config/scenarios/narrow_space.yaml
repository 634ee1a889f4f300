# The paper's narrow-space experiment: 5 trolleys (l = 1.98 m) weave through the six obstacles
# of maps/narrow_space; three pedestrians cross the passage in the gaps between obstacles, in
# front of the assembly, again and again (the paper's robots yielded 3 times).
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
    # Each walks back and forth across the passage (south wall y 0.2, north wall y 4.2) in a gap.
    - {count: 1, speed: 0.8, speed_sigma: 0.0, route: [[7.6, 0.7], [7.6, 3.7]], start_offset: 0.0}
    - {count: 1, speed: 0.7, speed_sigma: 0.0, route: [[14.0, 3.7], [14.0, 0.7]], start_offset: 1.0}
    - {count: 1, speed: 0.9, speed_sigma: 0.0, route: [[20.4, 0.7], [20.4, 3.7]], start_offset: 2.0}
  faults: []
