# Issue 19, people as soft constraints: 5 trolleys cross the south part of maps/populated_hall,
# 16 m east along y = 3.5, among 20 people: 6 walk toward the assembly along its path (lane
# y = 4.7), 4 walk its way (lane y = 2.3, faster: they overtake it), 10 cross it back and forth
# (north-south at x = 6.5, 10.5, 13 and 17). All loop, so the hall stays as busy for the whole
# run. Run with pass_people:=true (pass where there is room at the social distance) and false (the
# paper's yield and wait) on the same seed: scripts/compare-pass-yield.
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
    # across the path, back and forth between y = 1.6 and y = 8.0
    - {count: 2, speed: 0.9, speed_sigma: 0.1, spacing: 6.4, start_offset: 1.0, route: [[6.5, 8.0], [6.5, 1.6]]}
    - {count: 3, speed: 1.0, speed_sigma: 0.1, spacing: 4.3, start_offset: 3.0, route: [[10.5, 1.6], [10.5, 8.0]]}
    - {count: 2, speed: 0.9, speed_sigma: 0.1, spacing: 6.4, start_offset: 5.0, route: [[13.0, 8.0], [13.0, 1.6]]}
    - {count: 3, speed: 1.0, speed_sigma: 0.1, spacing: 4.3, start_offset: 0.0, route: [[17.0, 1.6], [17.0, 8.0]]}
  faults: []
