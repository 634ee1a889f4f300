# The paper's populated-hall experiment: 8 trolleys (l = 2.56 m) cross a 30 x 20 m hall with many
# people walking; lower speed limits and accelerations. Several routes cross the assembly's
# reference route (east 6.5 m, left arc, north 8 m, right arc, east 11 m; see maps/README.md).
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
    # Crosses the first (eastward) leg in front of the assembly.
    - {count: 1, speed: 0.9, route: [[10.5, 1.2], [10.5, 5.8]]}
    # Cross the northward leg (x ~ 12).
    - {count: 2, speed: 1.0, spacing: 6.0, route: [[9.0, 11.0], [14.0, 11.7]]}
    # Cross the last (eastward) leg (y 16.5).
    - {count: 2, speed: 1.1, spacing: 4.0, route: [[19.0, 17.9], [19.0, 14.8], [21.0, 14.8], [21.0, 17.9]]}
    # Stroll around the hall, clockwise and counter-clockwise.
    - {count: 3, speed: 1.2, spacing: 12.0, route: [[2.0, 8.5], [28.0, 8.5], [28.0, 12.0], [2.0, 12.0]]}
    - {count: 2, speed: 0.8, spacing: 15.0, route: [[4.0, 5.0], [4.0, 15.0], [26.0, 15.0], [26.0, 5.0]]}
  faults: []
