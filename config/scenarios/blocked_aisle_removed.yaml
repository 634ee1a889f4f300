# Issue 19, replanning, second variant: as blocked_aisle.yaml, but the cart is taken away again 20 s
# after it was parked (t = 28 s). The assembly replans around it as soon as it is classified static;
# once it is gone the planner clears it from its local layer. The goal is reached either way, with
# no contact.
scenario:
  name: blocked_aisle_removed
  map: warehouse_aisles.yaml
  trolley_count: 5
  seed: 5
  duration: 60.0
  start: {x: 2.5, y: 2.2, yaw: 0.0}
  goal: {x: 21.0, y: 2.2, yaw: 0.0}
  speed_limits: {leader_v_max: 0.6, follower_v_max: 0.7, w_max: 1.0, a_max: 0.5, alpha_max: 1.0}
  people: []
  faults: []
  objects:
    # a cleaning cart across the planned path (y 0.8 - 2.4), 1.0 m high
    - {name: cart, shape: box, x: 12.0, y: 1.6, yaw: 0.0, length: 1.2, width: 1.6, height: 1.0, appear_time: 8.0, remove_time: 28.0}
