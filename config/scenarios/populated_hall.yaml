# The paper's populated-hall experiment: 8 trolleys (l = 2.56 m) cross a 30 x 20 m hall with many
# people walking; lower speed limits and accelerations. Three people cross the assembly's path,
# seven more stroll beside it.
scenario:
  name: populated_hall
  map: populated_hall.yaml
  trolley_count: 8
  seed: 3
  duration: 150.0
  start: {x: 3.0, y: 3.5, yaw: 0.0}
  goal: {x: 25.5, y: 16.5, yaw: 0.0}
  speed_limits: {leader_v_max: 0.5, follower_v_max: 0.58, w_max: 0.8, a_max: 0.3, alpha_max: 0.6}
  people:
    # Cross the assembly's path (the planner's: east-north-east, then north-east to the goal) once
    # each, in front of it, and leave the hall (one-way routes).
    - {count: 1, speed: 0.9, speed_sigma: 0.0, loop: false, start_time: 2.0, route: [[7.5, 0.8], [7.5, 5.7], [4.5, 6.8]]}
    - {count: 1, speed: 1.0, speed_sigma: 0.0, loop: false, start_time: 38.0, route: [[16.8, 8.6], [23.5, 8.6]]}
    - {count: 1, speed: 1.0, speed_sigma: 0.0, loop: false, start_time: 58.0, route: [[23.4, 18.3], [23.4, 12.2]]}
    # Stroll in parts of the hall beside the path (seen on the side: Limited Navigation).
    - {count: 3, speed: 1.1, spacing: 7.0, route: [[21.0, 2.3], [28.0, 2.3], [28.0, 5.0], [21.0, 5.0]]}
    - {count: 2, speed: 0.9, spacing: 12.0, route: [[2.5, 11.0], [9.0, 11.0], [9.0, 17.0], [2.5, 17.0]]}
    - {count: 2, speed: 1.0, spacing: 8.0, route: [[24.5, 6.0], [28.5, 6.0], [28.5, 11.5], [24.5, 11.5]]}
  faults: []
