# Issue 19, replanning: 5 trolleys drive east along the south aisle of maps/warehouse_aisles; a cart
# the map does not know is parked in the aisle once the transport is under way (after the plan was
# made). It leaves a 0.6 m gap to the south wall (people only) and 1.8 m on its north side: the
# obstacle detector classifies it static after its still time, the planner replans around it (within
# 3 s, the target) and the assembly reaches the goal. Short on purpose (make test).
scenario:
  name: blocked_aisle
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
    - {name: cart, shape: box, x: 12.0, y: 1.6, yaw: 0.0, length: 1.2, width: 1.6, height: 1.0, appear_time: 8.0}
