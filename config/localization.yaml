# trolley_localization/LocalizationNodelet (launch/include/localization.launch), one per robot.
# The paper's AMCL: Monte Carlo localization (KLD-sampling, likelihood field, augmented MCL) with a
# robust scan-to-map refinement on top. Units REP 103 (m, rad, s). Every key is type-checked and
# validated at start-up: a bad value stops the nodelet naming the key. Omitted keys keep the
# defaults written here (the core's struct initialisers).

# --- ROS side ----------------------------------------------------------------------------------
# robot: leader              # set by the launch file: topics /<robot>/..., frames <robot>/odom, <robot>/base_link
input: cloud                 # cloud: sensor_msgs/PointCloud2 on cloud_topic (x y z FLOAT32 [+ ring]);
                             # scan: sensor_msgs/LaserScan on scan_topic
# cloud_topic: /leader/lidar/points   # default /<robot>/lidar/points
# scan_topic: /leader/scan            # default /<robot>/scan
# odom_frame: leader/odom             # default <robot>/odom
# base_frame: leader/base_link        # default <robot>/base_link
map_topic: /map              # nav_msgs/OccupancyGrid (latched); a new map rebuilds the distance field, the pose is kept
map_frame: map
publish_tf: true             # tf map -> <robot>/odom (the simulator's is off when the localizer runs)
publish_unconverged: false   # true: also publish the pose while the particles have not converged
transform_tolerance: 0.1     # map->odom is stamped this far ahead of the scan, as AMCL does [s]
odom_timeout: 0.2            # wait this long for tf odom->base_link at the scan's stamp [s]
scan_timeout: 0.5            # no usable scan for this long: ERROR, the pose carried by odometry with a growing covariance [s]
publish_rate: 10.0           # rate of that watchdog [Hz]
particles_rate: 2.0          # /<robot>/localization/particles (PoseArray, only with subscribers); 0: off [Hz]
min_score: 0.3               # refinement score (mean exp(-r^2/2c^2)) below this: diagnostics WARN [-]
# initial pose (as AMCL's initial_pose_x/y/a): used at start when set_initial_pose is true
set_initial_pose: false
initial_pose_x: 0.0          # [m]
initial_pose_y: 0.0          # [m]
initial_pose_a: 0.0          # [rad]
initial_cov_xx: 0.0625       # [m^2]
initial_cov_yy: 0.0625       # [m^2]
initial_cov_aa: 0.01         # [rad^2]
# initial_pose_topic: ""     # one-shot source of the initial pose (the simulator's truth+noise; launch sets it)
cloud:                       # a cloud with fewer valid returns is a blind LiDAR: dropped (ERROR)
  min_valid_points: 200
  min_valid_fraction: 0.02
  min_return_range: 0.1      # [m]

# --- 2D scan from the cloud (the mount comes from tf <robot>/base_link -> the cloud's frame) ------
scan:
  z_min: 0.3                 # height band in the base frame [m]: above the floor and the robots' chassis ...
  z_max: 1.95                # ... below the walls' top (2 m in the simulator)
  rings: []                  # rings kept (empty: all), e.g. [56, 60, 64, 68, 72] for an OS1-128
  range_min: 0.5             # [m] closer returns are the robot itself
  range_max: 40.0            # [m]
  voxel: 0.05                # one point per 5 cm cell [m]
  max_points: 1500           # cap after the voxel filter [-]

# --- distance field ----------------------------------------------------------------------------
field:
  max_distance: 1.0          # clamp of the signed distance [m]
  occupied_threshold: 65     # OccupancyGrid value of a wall

# --- particle filter (AMCL's names in brackets) -------------------------------------------------
filter:
  min_particles: 200         # [min_particles]
  max_particles: 3000        # [max_particles]
  kld_err: 0.01              # [kld_err]
  kld_z: 2.33                # upper standard normal quantile (2.33: 99 %) [kld_z]
  bin_xy: 0.5                # KLD histogram bin [m]
  bin_yaw: 0.1745            # [rad]
  resample_ess_ratio: 0.5    # resample when the effective sample size < this x particles
  alpha_slow: 0.001          # [recovery_alpha_slow]
  alpha_fast: 0.1            # [recovery_alpha_fast]
  injection_threshold: 0.1   # inject free-space poses only when 1 - w_fast/w_slow exceeds this
  candidate_density: 4.0     # sensor resetting / global localization: candidate positions per m^2 of free space (a stratified lattice)
  min_candidates: 3000       # ... at least (small maps)
  max_candidates: 40000      # ... at most
  candidate_yaws: 72         # headings per candidate position
  candidate_beams: 24        # beams of the coarse candidate score
  polish: 200                # best candidates (coarse score, exact pruning) refined by the scan matcher
  candidate_truncation: 0.4  # coarse score: sum of per-beam squared distances truncated at this [m]
  reset_modes: 30            # distinct refined candidates (cluster_radius apart) the particles are drawn around
  local_radius: 4.0          # an injection also searches a dense lattice within this of the last pose (0: off) [m]
  local_step: 0.2            # its spacing [m]
  local_yaw: 0.6             # ... headings within this of the last pose's [rad]
  local_share: 0.5           # share of the injected particles drawn around the 3 best local modes
  injection_global_share: 0.25  # an injection with a local search scores this random share of the global lattice (CPU while tracking)
  free_clearance: 0.2        # free-space poses keep this far from walls [m]
  cluster_radius: 1.0        # estimate = weighted mean around the heaviest bin [m]
  converged_std_xy: 0.3      # converged when the cluster's std-dev is below this ... [m]
  converged_std_yaw: 0.15    # ... and this [rad]
  converged_weight: 0.8      # ... and it holds this share of the weight
  mode_weight: 0.3           # or, after a good pose, the tight cluster nearest to it holding this share of the heaviest's weight (symmetric maps)
  max_modes: 5               # clusters considered
  search_budget: 500000      # candidate search (global localization, kidnap recovery) work per scan [distance-field
                             # lookups; 20-30 ns each on a quiet core in a 60 x 30 m map (~12 ms), up to ~10x that
                             # on the airport map with the machine loaded]: a search (10-40 M lookups) runs over
                             # several scans instead of stalling one (the pose and map->odom keep coming);
                             # 0: each search at once (blocking, the former behaviour)
  seed: 1                    # random generator seed (deterministic given the same inputs)
motion:                      # odometry motion model [odom_alpha1..4], variances per unit^2
  alpha1: 0.05               # rotation from rotation
  alpha2: 0.01               # rotation from translation
  alpha3: 0.05               # translation from translation
  alpha4: 0.01               # translation from rotation
sensor:                      # likelihood field [laser_z_hit, laser_z_rand, laser_sigma_hit, laser_max_beams]
  z_hit: 0.8
  z_rand: 0.2
  sigma_hit: 0.08            # [m]
  max_beams: 60
  independent_beams: 10.0    # the scan's log-likelihood counts as this many independent beams

# --- refinement (robust Levenberg-Marquardt on the distance field) -------------------------------
refine: true                 # false: MCL alone (the baseline of loc_bench)
refine_feedback: true        # shift the particles by the accepted correction
refine_min_inlier_ratio: 0.4 # accept the refinement only with this share of inliers ...
refine_max_correction: 0.5   # ... moving the MCL estimate less than this [m] ...
refine_max_correction_yaw: 0.2  # ... and this [rad]
prior_min_std_xy: 0.02       # the MCL covariance as prior, std-devs floored [m]
prior_min_std_yaw: 0.01      # [rad]
matcher:
  loss: cauchy               # cauchy | huber: people and the trolley stack in the beams are outliers
  loss_scale: 0.05           # [m]
  max_iterations: 30
  inlier_distance: 0.1       # [m]
  min_points: 20
  covariance_floor_xy: 0.005 # added std-dev [m]
  covariance_floor_yaw: 0.002  # [rad]

# --- triggers and health -----------------------------------------------------------------------
update_min_d: 0.05           # update after this much travel ... [update_min_d] [m]
update_min_a: 0.05           # ... or this much turning [update_min_a] [rad]
update_min_rate: 2.0         # ... or at least this often while still [Hz]
odom_jump_distance: 1.0      # an odometry step longer than this between scans is a jump: not applied [m]
odom_jump_angle: 1.0         # [rad]
covariance_growth_xy: 0.1    # without a good update the std-dev grows by this per sqrt(s) [m/sqrt(s)]
covariance_growth_yaw: 0.05  # [rad/sqrt(s)]
