# LiDAR dynamic-obstacle detector (trolley_obstacle_detect/ObstacleDetectNodelet).
# Units REP 103 (m, s). Checked at start-up by DetectorParams/TrackerParams::validate(): a value of the
# wrong type (text, a list, 2.5 for an integer, 1 for true/false), NaN or out of range is a FATAL naming
# the key, and the nodelet does not load (its spawner exits non-zero).
# The assembly (robot and stack boxes, LiDAR mounts) comes from /trolley/assembly only.
# Live-tunable (rqt_reconfigure, cfg/Detector.cfg): the filters from ground_z_max on, clustering except
# cell_size, classification, and tf_wait/tf_tolerance/pair_tolerance/follower_max_age/state_timeout; a set
# that fails validation is rejected whole (logged) and the previous values stay.

map_frame: map
use_follower: true          # also use /follower/lidar/points (sees the stack's sides and rear)
pair_tolerance: 0.02        # a leader cloud is processed at once with a follower cloud this close in time;
                            # otherwise it waits for the follower's next cloud (until the next leader cloud) [s]
follower_max_age: 0.15      # a waiting leader cloud takes a follower cloud up to this far apart in time [s]
primary_timeout: 0.5        # no leader cloud for this long: follower clouds are processed alone [s]
state_timeout: 0.3          # /trolley/state must be this close to the cloud's stamp (else skip) [s]
tf_wait: 0.05               # wait this long (ROS time) for tf map->lidar at the cloud's stamp [s]
tf_tolerance: 0.1           # then accept the latest tf map->lidar when this close to the cloud's stamp [s]

# 1. point filters (map frame; the floor is z = 0)
min_range: 0.4              # drop returns closer to the sensor (marker, mount) [m]
max_range: 12.0             # drop returns farther away [m]
ground_z_max: 0.15          # points below this height are ground [m]
max_z: 2.3                  # points above are ignored (ceiling, signs) [m]
map_tolerance: 0.2          # points within this distance of an occupied map cell are background [m]
map_tolerance_per_m: 0.035  # ... plus this per metre of the point's range [m/m]: the localisation's heading error
                            # (sim: 1 deg sigma) moves a wall at 5 m by ~0.1-0.25 m; with 0 those wall points made
                            # 2-5 phantom obstacles (and stops) per narrow-space run. 0.035: 2 deg, 0.62 m at 12 m
unknown_is_background: true # unknown cells and points outside the map count as background
assembly_margin: 0.15       # robot and stack boxes grown by this (localisation error, e_p) [m]

# 1b. a blind LiDAR (every cloud, both robots). Each cloud's layout is checked first (fields, sizes,
# byte order: trolley_common/cloud_layout.h); then a scan needs at least max(min_valid_points,
# min_valid_fraction x width x height) valid returns (finite, >= min_return_range from the sensor).
# A malformed or blind cloud gives NO /trolley/obstacles for its scan (the FSA stops on stale
# obstacles), a throttled ERROR "LiDAR returned N of M points ..." and diagnostics ERROR; never
# "0 obstacles". Healthy scans of the test room: 16 rings (the simulator) ~15000 returns, OS1-128
# ~124000 of 131072 (the simulator's cloud is unorganised, so min_valid_points decides there).
min_valid_points: 1000      # [-] 0: no floor
min_valid_fraction: 0.2     # of width x height, for organised clouds with missing returns as NaN/0 [-]
min_return_range: 0.1       # closer points are no returns (Ouster's zeros, a covered window) [m]

# 2. clustering (ground-plane cells, PCL Euclidean cluster extraction on the cell centroids)
cell_size: 0.1              # [m]
min_cell_points: 2          # cells with fewer points are noise [-]
cluster_tolerance: 0.3      # [m]
min_cluster_points: 10      # [-]
max_obstacle_radius: 1.2    # bigger clusters (unmapped structure) are not reported [m]: half the cluster's largest
                            # extent is compared (a box seen as an L: its half diagonal), not the radius around
                            # the centroid, which overstates an L (a 1.2 x 1.6 m cart: 1.2 m, its track flickered)

# 3. classification: CLASS_PERSON when footprint radius and top height fit a person
person_min_radius: 0.08     # [m]
person_max_radius: 0.6      # [m]
person_min_top: 0.9         # [m]
person_max_top: 2.3         # [m]
person_min_span: 0.2        # a person-like cluster spans at least this height (z_max - z_min) [m]: a thinner one is a
                            # horizontal surface seen from above. The LiDAR (1.3 m) sees the top of a 1.0 m cart as
                            # ring arcs 1-2 m apart that cluster apart from its faces; such an arc (radius 0.2-0.6 m,
                            # top 1.0 m) was a "person" standing at the cart (the behaviour selector waited for it)

# 4. tracking: constant-velocity Kalman filter per track, greedy nearest-neighbour association
tracker:
  gate: 0.8                 # association gate, detection to predicted position [m]
  sigma_accel: 1.5          # process noise, white acceleration [m/s^2]
  sigma_meas: 0.08          # cluster centroid noise [m]
  initial_speed_sigma: 1.0  # initial velocity uncertainty [m/s]
  confirm_hits: 2           # hits before a track is reported [-]
  max_misses: 5             # a confirmed track dies after this many missed frames [-]
  publish_max_misses: 2     # still reported (predicted) while missed at most this often [-]
  max_dt: 1.0               # a longer gap between frames restarts tracking [s]
  class_smoothing: 0.3      # EMA weight of the newest person vote [-]
  # static objects (issue 19): a track that is not person-like and stays still for longer than
  # static_time is reported CLASS_STATIC (the map background is removed before clustering, so it is
  # an unmapped object: a parked trolley, a cart); the planner puts it into its local layer and
  # replans around it. Person-like tracks stay CLASS_PERSON however long they stand (the behaviour
  # selector yields to them). still_time in every Obstacle says how long the track has been still.
  static_time: 3.0          # [s]
  still_speed: 0.5          # person-like tracks still: filtered speed at most this [m/s] (centroid jitter of 3 cm sigma gives
                            # Kalman speeds up to ~0.36 m/s on a parked object)
  still_radius: 0.25        # ... and within this of where it came to rest (centroid jitter ~0.05 m) [m]
  still_size_factor: 0.3    # a track that is not person-like is still while within still_radius + this x its radius of
                            # where it came to rest, whatever its Kalman speed: the visible part of a large object
                            # changes with the view (one LiDAR or both, a face, its top), a parked 1.2 x 1.6 m cart's
                            # centroid jumped 0.35 m and its speed reached 1 m/s. Static after static_time in that
                            # circle: mean speed below (0.25 + 0.3 x 1.0) / 3 = 0.18 m/s for the cart [-]
  inherit_time: 3.0         # a confirmed non-person track that was still and dies (missed frames) leaves its resting
                            # place for this long; a track born there (within still_radius, a not person-like cluster
                            # of a radius within still_radius of it) inherits its still time, so a parked cart whose
                            # track is lost for a moment stays static. A person-like vote cancels it. 0: off [s]
  # A static object is reported as the box of everything seen of it since it came to rest (centre,
  # radius = half diagonal). The box grows only by what is plausibly the same object: a detection
  # whose extent is within static_join of it, the union at most max_static_size on a side; a static
  # track takes no other detection (a cluster beside it, or merged with it, gets its own track: the
  # 0.8 m gate let such clusters grow the box). A static object whose centroid leaves its still
  # circle because a new face came into view (points adjacent to the box) keeps its still time (the
  # behaviour selector does not stop for an 'unknown' object while the assembly drives along it).
  # Where the assembly is, the object is not: the reported disc keeps static_clearance off the
  # assembly's footprint (grown by assembly_margin), down to the box's inscribed half side; the disc of
  # a 1.2 x 1.6 m cart's full box (radius 1.0 m) reaches 0.2 m beyond its long sides, over an assembly
  # passing close to them.
  static_join: 0.3          # [m] (cluster_tolerance: faces of one object are clustered within it)
  max_static_size: 2.5      # [m] (2 x max_obstacle_radius, a little more)
  static_clearance: 0.25    # [m] the planner's layer disc (+ replanning/inflation 0.15) touches its footprint
                            # (+ safety_margin 0.10) at 0.15 + 0.10 - assembly_margin 0.15 = 0.10; 0.15 more for
                            # the replan's start 1 s ahead and the grid cells
