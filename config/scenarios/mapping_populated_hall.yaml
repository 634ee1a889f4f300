# Mapping drive in the populated hall (trolley_mapping's sim_mapping_drive, scripts/map-from-sim):
# one robot without trolleys drives round the hall, then through its middle, revisiting the start
# area, the south aisle and the east side (loops), while people walk across its way. The `scenario:`
# part is a plain trolley_sim scenario (map, people, seed); `mapping:` is the drive.
scenario:
  name: mapping_populated_hall
  map: populated_hall.yaml
  trolley_count: 1
  seed: 21
  duration: 400.0
  start: {x: 3.0, y: 3.5, yaw: 0.0}
  goal: {x: 4.5, y: 3.5, yaw: 0.0}
  people:
    - {count: 3, speed: 1.0, spacing: 9.0, route: [[12.0, 2.3], [12.0, 17.5], [18.0, 17.5], [18.0, 2.3]]}
    - {count: 2, speed: 0.9, spacing: 10.0, route: [[2.5, 12.0], [27.5, 12.0]]}
    - {count: 2, speed: 1.1, spacing: 6.0, route: [[20.0, 5.0], [27.5, 5.0], [27.5, 8.0], [20.0, 8.0]]}
    - {count: 1, speed: 0.8, speed_sigma: 0.0, route: [[9.0, 15.0], [6.0, 15.0]]}
  faults: []
mapping:
  robot: leader
  speed: 0.6                 # [m/s]
  yaw_rate_max: 0.8          # [rad/s]
  odom_scale_error: 0.01     # wheel odometry: distance 1 % long, rotation 2 % large, plus OU slip
  odom_yaw_scale_error: 0.02
  slip_sigma: 0.02
  yaw_slip_sigma: 0.03
  lidar_rings: 16
  # round the hall (counter-clockwise), then the middle: north at x 11.25, south at x 18.75, back
  # west along y 8.3 to the start area
  route: [[3.0, 3.5], [25.0, 3.5], [25.0, 16.5], [4.5, 16.5], [4.5, 3.5], [11.25, 3.5], [11.25, 16.5],
          [18.75, 16.5], [18.75, 3.5], [25.0, 3.5], [25.0, 8.3], [4.5, 8.3], [4.5, 3.5], [8.0, 3.5]]
