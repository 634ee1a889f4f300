# Reverse-manoeuvre cases of planner_bench (issue 19 part 3): goals a forward-only assembly cannot
# reach, each planned with allow_reverse true (target: success, valid, < 100 ms) and false (target:
# NO_PATH at once, not TIMEOUT after the budget). Maps "synthetic:<name>" are the unit tests' maps
# (test/unit/test_maps.h: deadEnd(), turnAround()); params override the planner defaults like
# --param (here the deployed 35 deg steer limit of config/planner.yaml). rrt: false skips the
# RRT*/BIT* comparison (it is about path length, not about reversing).
cases:
  - {name: dead_end_out_5,         map: "synthetic:dead_end",    trolleys: 5, start: [11.0, 5.0, 0.0],  goal: [3.0, 5.0, 3.14159265], rrt: false, params: {max_steer_deg: 35.0, allow_reverse: true}}
  - {name: dead_end_out_5_forward, map: "synthetic:dead_end",    trolleys: 5, start: [11.0, 5.0, 0.0],  goal: [3.0, 5.0, 3.14159265], rrt: false, params: {max_steer_deg: 35.0, allow_reverse: false}}
  - {name: dead_end_in_5,          map: "synthetic:dead_end",    trolleys: 5, start: [3.0, 5.0, 0.0],   goal: [11.0, 5.0, 3.14159265], rrt: false, params: {max_steer_deg: 35.0, allow_reverse: true}}
  - {name: dead_end_in_5_forward,  map: "synthetic:dead_end",    trolleys: 5, start: [3.0, 5.0, 0.0],   goal: [11.0, 5.0, 3.14159265], rrt: false, params: {max_steer_deg: 35.0, allow_reverse: false}}
  - {name: turn_around_5,          map: "synthetic:turn_around", trolleys: 5, start: [6.0, 2.75, 0.0],  goal: [6.0, 2.75, 3.14159265], rrt: false, params: {max_steer_deg: 35.0, allow_reverse: true}}
  - {name: turn_around_5_forward,  map: "synthetic:turn_around", trolleys: 5, start: [6.0, 2.75, 0.0],  goal: [6.0, 2.75, 3.14159265], rrt: false, params: {max_steer_deg: 35.0, allow_reverse: false}}
