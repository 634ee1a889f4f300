# The short mapping drive of the populated hall for the tests (scripts/map-from-sim, trolley_mapping's
# test): one lap round the hall and back along the south aisle past the start (a loop), people walking.
scenario:
  name: mapping_populated_hall_short
  map: populated_hall.yaml
  trolley_count: 1
  seed: 22
  duration: 200.0
  start: {x: 3.0, y: 3.5, yaw: 0.0}
  goal: {x: 10.0, y: 3.5, yaw: 0.0}
  people:
    - {count: 2, speed: 1.0, spacing: 12.0, route: [[12.0, 2.3], [12.0, 17.5], [18.0, 17.5], [18.0, 2.3]]}
    - {count: 1, speed: 0.9, route: [[2.5, 12.0], [27.5, 12.0]]}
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
  route: [[3.0, 3.5], [25.0, 3.5], [25.0, 16.5], [4.5, 16.5], [4.5, 3.5], [12.0, 3.5]]
