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
    # Cross the assembly's route once each, in front of it, and leave the hall (one-way routes).
    - {count: 1, speed: 0.9, speed_sigma: 0.0, loop: false, start_time: 2.0,
       route: [[7.5, 0.8], [7.5, 6.0], [5.0, 7.5]]}
    - {count: 1, speed: 1.0, speed_sigma: 0.0, loop: false, start_time: 26.0,
       route: [[8.0, 10.8], [16.0, 10.8], [17.0, 7.5]]}
    - {count: 1, speed: 1.0, speed_sigma: 0.0, loop: false, start_time: 52.0,
       route: [[19.0, 18.8], [19.0, 12.0]]}
    # Stroll in parts of the hall beside the route (seen on the side: Limited Navigation).
    - {count: 3, speed: 1.1, spacing: 10.0, route: [[16.0, 2.5], [27.0, 2.5], [27.0, 7.0], [16.0, 7.0]]}
    - {count: 2, speed: 0.9, spacing: 12.0, route: [[2.5, 11.5], [8.0, 11.5], [8.0, 18.5], [2.5, 18.5]]}
    - {count: 2, speed: 1.0, spacing: 9.0, route: [[17.0, 9.5], [27.0, 9.5], [27.0, 13.0], [17.0, 13.0]]}
  faults: []
