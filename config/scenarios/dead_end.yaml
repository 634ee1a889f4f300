# Issue 19, reverse manoeuvre: 5 trolleys stand in the 2 m wide dead-end corridor of maps/dead_end,
# facing its closed end (0.7 m ahead of the leader's chassis). The goal lies in the hall behind them:
# a forward-only assembly cannot reach it (no room to turn in the corridor); with reverse allowed the
# planner backs it out (the follower leading) and the NMPC tracks that, bearings within the limits.
scenario:
  name: dead_end
  map: dead_end.yaml
  trolley_count: 5
  seed: 7
  duration: 60.0
  start: {x: 11.8, y: 4.0, yaw: 0.0}
  goal: {x: 5.5, y: 4.0, yaw: 0.0}
  speed_limits: {leader_v_max: 0.6, follower_v_max: 0.7, w_max: 1.0, a_max: 0.5, alpha_max: 1.0}
  people: []
  faults: []
