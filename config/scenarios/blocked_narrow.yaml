# Issue 19, no way around: 5 trolleys in maps/narrow_space; a cart is parked in the first 1.8 m gap
# (north of the first obstacle, x 6.0) after the plan was made. The only other way, between the
# obstacle and the south wall (0.45 m), is for people. The planner finds no path around it: the
# Transport action ends with BLOCKED after its patience, the assembly standing still, no contact.
scenario:
  name: blocked_narrow
  map: narrow_space.yaml
  trolley_count: 5
  seed: 6
  duration: 60.0
  start: {x: 2.5, y: 2.2, yaw: 0.0}
  goal: {x: 25.5, y: 2.2, yaw: 0.0}
  speed_limits: {leader_v_max: 0.6, follower_v_max: 0.7, w_max: 1.0, a_max: 0.5, alpha_max: 1.0}
  people: []
  faults: []
  objects:
    # fills the gap between the first obstacle's tip (y 2.4) and the north wall (y 4.2)
    - {name: cart, shape: box, x: 6.0, y: 3.3, yaw: 0.0, length: 0.8, width: 1.8, height: 1.0, appear_time: 3.0}
