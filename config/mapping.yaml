# trolley_mapping (build_map --config, the online mapping nodelet's private parameters). Units REP 103.
# Every key is optional; the defaults are the core's (trolley_mapping/mapper.h, mapping_params.h).
resolution: 0.05             # output map cell [m] (0.05 .. 0.1; the planner uses 0.25 m cells anyway)
initial_pose: {x: 0.0, y: 0.0, yaw: 0.0}  # first key scan's pose in the map frame (build_map --initial-pose)
# --- key scans -----------------------------------------------------------------------------------
key_distance: 0.20           # a new key scan (graph node) once odometry moved this far [m] ...
key_angle: 0.17              # ... or turned this much [rad]
scan_voxel: 0.025            # key scans thinned to one point per voxel [m]
min_scan_points: 30          # fewer points: the scan is empty, skipped and counted
# --- matching (front end: scan-to-submap on the shared distance-field matcher) ----------------------
match_voxel: 0.05            # the points matched are thinned to this voxel [m] (0.10: airport wall RMS 3.8 cm, 0.05: 2.7)
match_max_range: 20.0        # farther points are not matched [m]
match_resolution: 0.025      # submap occupancy grid cell [m]
match_sigma: 0.05            # likelihood width of a submap point in the window search [m]
submap_scans: 15             # key scans in the front end's submap
submap_rebuild_every: 3      # rebuilt every this many key scans (and after a loop closure)
field_max_distance: 0.5      # submap distance fields clamped here [m]
point_sigma: 0.03            # a point's std-dev to its wall: weighs the odometry prior against the points [m]
front_min_inliers: 0.5       # share of matched points within matcher/inlier_distance for a good match
front_linear_window: 0.25    # window search (used when the prior match fails), half width [m]
front_angular_window: 0.12   # [rad]
front_min_score: 0.35        # window search result accepted at or above [0, 1]
match_sigma_xy: 0.01         # floor added to a match edge's std-dev [m]
match_sigma_yaw: 0.002       # [rad]
odom_sigma_xy_per_m: 0.05    # odometry edge (match failed) std-dev per metre driven [m/m]
odom_sigma_yaw_per_rad: 0.05 # per radian turned [rad/rad]
odom_sigma_yaw_per_m: 0.02   # per metre driven [rad/m]
# --- loop closure (branch-and-bound correlative search, refined, Huber loss in the graph) ------------
loop:
  every: 3                   # try every this many key scans
  cooldown: 10               # none for this many key scans after an accepted one
  min_gap: 40                # the candidate is at least this many key scans older ...
  min_travel: 8.0            # ... and this much driving back [m]
  search_radius: 4.0         # candidates within this distance of the current estimate [m]
  submap_half: 10            # the candidate's submap: key scans within this many of it
  linear_window: 1.5         # search window, half width [m]
  angular_window: 0.35       # [rad]
  depth: 6                   # branch-and-bound levels (coarsest block 2^(depth-1) cells)
  min_score: 0.50            # accepted at or above (mean likelihood) [0, 1]
  max_ambiguity: 0.85        # ... when the best score elsewhere (outside exclusion_radius) is at most this share
  exclusion_radius: 0.5      # [m]
  min_inliers: 0.6           # refined match: share of points that fit
  max_sigma_xy: 0.05         # refined match: position std-dev at most [m]
  max_sigma_yaw: 0.02        # refined match: heading std-dev at most [rad]
  sigma_xy: 0.02             # floor added to a loop edge's std-dev [m]
  sigma_yaw: 0.005           # [rad]
  # intermediate closures: long before a loop ends, a key scan is matched against an older submap seen
  # from across the hall (the airport's 170 m loop otherwise bent smoothly by 6-10 cm before its end)
  near_radius: 25.0          # candidates within this distance of the current estimate (0: none) [m]
  near_min_travel: 30.0      # ... driven at least this long ago [m]
  near_every: 15             # tried every this many key scans (when no revisit candidate) [-]
  near_submap_half: 20       # the candidate's submap: key scans within this many of it [-]
  near_drift_per_m: 0.001    # relative position std-dev per metre driven between them: window 3 sigma [m/m]
  near_drift_yaw_per_m: 0.0002 # relative heading std-dev per metre [rad/m]
  near_min_window: 0.15      # window half width at least [m] (at most linear_window)
  near_min_angular_window: 0.03 # [rad] (at most angular_window)
  near_min_overlap: 0.3      # share of the key scan's points within the window of the submap's, at least;
                             # only those are searched and refined (score, ambiguity, inliers, covariance as above)
matcher:                     # trolley_localization's scan matcher
  loss_scale: 0.05           # Cauchy scale [m]
  max_iterations: 30
  inlier_distance: 0.1       # [m]
  min_points: 20
graph:
  max_iterations: 50         # Levenberg-Marquardt iterations per optimization
  loop_loss_scale: 1.0       # Huber scale of loop edges (whitened residual)
  robust_loop_edges: true
grid:                        # the output map: log-odds ray casting
  hit_probability: 0.70
  miss_probability: 0.40
  min_log_odds: -2.0
  max_log_odds: 3.5
  occupied_probability: 0.65 # rendered occupied above (map_server's occupied_thresh)
  free_probability: 0.196    # rendered free below (map_server's free_thresh)
  max_range: 30.0            # returns beyond are not hits; their beams clear up to here [m]
# --- LiDAR -> 2D scan (trolley_localization/scan2d.h) ---------------------------------------------
scan:
  lidar_x: 0.20              # LiDAR in base_link when the bag has no /tf_static for it [m]
  lidar_y: 0.0
  lidar_z: 1.30
  lidar_yaw: 0.0             # [rad]
  z_min: 0.30                # height band in base_link: floor and ceiling returns dropped [m]
  z_max: 1.80
  range_min: 0.50            # [m]
  range_max: 30.0            # [m]
  voxel: 0.025               # [m]
  max_points: 4000
  column_merge: true         # merge the returns of each column on one surface into their mean (column_scan.h):
                             # n rings on a wall divide the 2.5 cm range noise by sqrt(n); a person in front stays apart
  columns: 1024              # the LiDAR's columns per revolution (OS1: 512, 1024 or 2048) [-]
  merge_gap: 0.10            # returns of a column farther apart in range are separate surfaces [m]
