# Mapping drive in the airport terminal's check-in hall (trolley_mapping's sim_mapping_drive,
# scripts/map-from-sim): one robot without trolleys drives a 170 m loop round four check-in islands
# (east along the entrance aisle, north at x 112, west along the security wall, south at x 60) and on
# along the entrance aisle past its start, with passengers walking to and from the check-in counters.
scenario:
  name: mapping_airport_terminal
  map: airport_terminal.yaml
  trolley_count: 1
  seed: 23
  duration: 400.0
  start: {x: 60.0, y: 3.5, yaw: 0.0}
  goal: {x: 80.0, y: 3.5, yaw: 0.0}
  people:
    - {count: 4, speed: 1.1, spacing: 14.0, route: [[58.0, 4.5], [58.0, 26.0], [62.0, 26.0], [62.0, 4.5]]}
    - {count: 3, speed: 1.0, spacing: 15.0, route: [[75.0, 27.5], [110.0, 27.5]]}
    - {count: 3, speed: 1.2, spacing: 12.0, route: [[80.0, 2.0], [114.0, 2.0], [114.0, 5.0], [80.0, 5.0]]}
  faults: []
mapping:
  robot: leader
  speed: 0.8
  yaw_rate_max: 1.0
  odom_scale_error: 0.01
  odom_yaw_scale_error: 0.02
  slip_sigma: 0.02
  yaw_slip_sigma: 0.03
  lidar_rings: 16
  route: [[60.0, 3.5], [112.0, 3.5], [112.0, 27.0], [60.0, 27.0], [60.0, 3.5], [80.0, 3.5]]
