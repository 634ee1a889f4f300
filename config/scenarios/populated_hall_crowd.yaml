# Issue 19, people as soft constraints: 5 trolleys cross the south part of maps/populated_hall,
# 16 m east along y = 3.5, among 20 people: 6 walk toward the assembly along its path (lane
# y = 4.7), 4 walk its way (lane y = 2.3, faster: they overtake it); these loop, so the hall stays
# as busy for the whole run. 10 more cross it once each (north-south at x = 6.5, 10.5, 13 and 17,
# spread over the first 45 s) and leave the hall. Run with pass_people:=true (pass where there is
# room at the social distance) and false (the paper's yield and wait) on the same seed:
# scripts/compare-pass-yield.
scenario:
  name: populated_hall_crowd
  map: populated_hall.yaml
  trolley_count: 5
  seed: 11
  duration: 90.0
  start: {x: 3.0, y: 3.5, yaw: 0.0}
  goal: {x: 19.0, y: 3.5, yaw: 0.0}
  speed_limits: {leader_v_max: 0.6, follower_v_max: 0.7, w_max: 1.0, a_max: 0.5, alpha_max: 1.0}
  people:
    # toward the assembly along its path (west on y = 4.7), back east on y = 8.0 north of the desk row
    - {count: 6, speed: 1.0, speed_sigma: 0.1, spacing: 10.0, start_offset: 2.0,
       route: [[28.0, 4.7], [1.5, 4.7], [1.5, 8.0], [28.0, 8.0]]}
    # its way, overtaking it (east on y = 2.3), back west on y = 11.5
    - {count: 4, speed: 1.1, speed_sigma: 0.1, spacing: 15.0, start_offset: 5.0,
       route: [[1.5, 2.3], [28.0, 2.3], [28.0, 11.5], [1.5, 11.5]]}
    # across the path once each, in front of the assembly's expected progress, and out through the
    # opposite wall (one-way: people enter at their first waypoint at start_time)
    - {count: 1, speed: 0.9, speed_sigma: 0.0, loop: false, start_time: 3.0, route: [[6.5, 8.0], [6.5, 0.8]]}
    - {count: 1, speed: 1.0, speed_sigma: 0.0, loop: false, start_time: 12.0, route: [[6.5, 0.8], [6.5, 8.0]]}
    - {count: 1, speed: 0.9, speed_sigma: 0.0, loop: false, start_time: 8.0, route: [[10.5, 1.6], [10.5, 8.0]]}
    - {count: 1, speed: 1.0, speed_sigma: 0.0, loop: false, start_time: 18.0, route: [[10.5, 8.0], [10.5, 1.6]]}
    - {count: 1, speed: 1.1, speed_sigma: 0.0, loop: false, start_time: 30.0, route: [[10.5, 1.6], [10.5, 8.0]]}
    - {count: 1, speed: 0.9, speed_sigma: 0.0, loop: false, start_time: 14.0, route: [[13.0, 8.0], [13.0, 0.8]]}
    - {count: 1, speed: 1.0, speed_sigma: 0.0, loop: false, start_time: 26.0, route: [[13.0, 0.8], [13.0, 8.0]]}
    - {count: 1, speed: 0.9, speed_sigma: 0.0, loop: false, start_time: 20.0, route: [[17.0, 1.6], [17.0, 8.0]]}
    - {count: 1, speed: 1.0, speed_sigma: 0.0, loop: false, start_time: 32.0, route: [[17.0, 8.0], [17.0, 1.6]]}
    - {count: 1, speed: 1.0, speed_sigma: 0.0, loop: false, start_time: 45.0, route: [[17.0, 1.6], [17.0, 8.0]]}
  faults: []
