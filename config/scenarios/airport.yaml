# Large-scale transport through maps/airport_terminal: 5 trolleys from the entrance aisle through
# the assisted security lane to the lounge of gate 6, with travellers in the check-in hall and
# the concourse, and one localization jump of the follower as AMCL would produce.
scenario:
  name: airport
  map: airport_terminal.yaml
  trolley_count: 5
  seed: 4
  duration: 500.0
  start: {x: 60.0, y: 3.5, yaw: 0.0}
  goal: {x: 110.0, y: 54.0, yaw: 1.5708}
  speed_limits: {leader_v_max: 0.6, follower_v_max: 0.7, w_max: 1.0, a_max: 0.5, alpha_max: 1.0}
  people:
    # Travellers crossing the entrance aisle toward the check-in islands, once, ahead of the assembly.
    - {count: 2, speed: 1.2, spacing: 3.0, loop: false, start_time: 15.0, route: [[73.0, 0.9], [73.0, 9.5]]}
    - {count: 2, speed: 1.0, spacing: 3.0, loop: false, start_time: 55.0, route: [[93.0, 9.5], [93.0, 1.0]]}
    # Walking the landside aisle north of the assembly's lane.
    - {count: 4, speed: 1.3, spacing: 20.0, route: [[15.0, 7.5], [150.0, 7.5]]}
    # Concourse traffic (y 31 - 48), both ways along the assembly's lane at y 38.
    - {count: 6, speed: 1.2, spacing: 25.0, route: [[20.0, 37.0], [150.0, 37.0], [150.0, 39.0], [20.0, 39.0]]}
  faults:
    - {type: localization_jump, robot: follower, time: 60.0, duration: 2.0, dx: 0.4, dy: -0.3, dyaw: 0.05}
