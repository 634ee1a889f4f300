# The paper's path-tracking experiment: 3 trolleys on two arcs (curvature +0.44 then -0.44 1/m)
# from (0, 0) to the goal centre (4.5, 4.2); stop within 0.3 m of the goal. No people.
# Poses are of the assembly reference point (midpoint of the rotation centres, yaw toward the
# leader) in the map frame [m, m, rad]; start/goal from maps/README.md.
scenario:
  name: tracking
  map: tracking_area.yaml        # relative to the workspace's maps/
  trolley_count: 3               # must match /trolley/assembly/trolley_count
  seed: 1                        # seeds slip, people, localization and LiDAR noise
  duration: 30.0                 # suggested run length [s]
  start: {x: 0.0, y: 0.0, yaw: 0.0072}
  goal: {x: 4.5, y: 4.2, yaw: 0.0072}
  speed_limits:                  # for the motion planner (the simulator does not enforce them)
    leader_v_max: 0.6            # [m/s]
    follower_v_max: 0.7          # [m/s]
    w_max: 1.0                   # [rad/s]
    a_max: 0.5                   # [m/s^2]
    alpha_max: 1.0               # [rad/s^2]
  people: []
  faults: []
