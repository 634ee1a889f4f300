# trolley_marker_detect: the leader's retroreflective marker in the follower's LiDAR.
# Loaded into the nodelet's private namespace by launch/include/marker.launch.
# Units REP 103 (metres, radians, seconds). Frames REP 105. A value of the wrong type (text, 2.5 for
# an integer), NaN or out of range is a FATAL naming the key, and the nodelet does not load.
#
# The marker's geometry (radius, height band), the stack length l = kappa(N), the bearing limit and
# the LiDAR mount come from /trolley/assembly (config/assembly.yaml, urdf/leader.urdf). To override
# the marker geometry here (e.g. a different cylinder), uncomment:
# radius: 0.05        # [m]
# z_min: 1.10         # bottom above the floor [m]
# z_max: 1.50         # top above the floor [m]

# Frames. The cloud arrives in lidar_frame; it is moved to base_frame with tf
# (robot_state_publisher's static base_link -> lidar), else with the assembly's lidar/follower mount.
base_frame: follower/base_link
lidar_frame: follower/lidar

# --- crop: where the leader's rotation centre can be -------------------------------------------
# Horizontal distance from the follower's rotation centre accepted for points: l +- range_margin.
# The stack is rigid (e_p of a few cm) but the marker's own radius and range noise add up. [m]
range_margin: 0.35
# Accepted bearing = assembly bearing_limit (45 deg) + this margin. [rad]
bearing_margin: 0.17
# The height band [z_min, z_max] is widened by this for the crop, so taller objects can be
# recognised as taller and rejected. [m]
z_crop_margin: 0.15
# Retroreflective threshold. The Ouster reflectivity convention: 0..100 diffuse, >100 retroreflective
# (the simulator follows it). [-]
intensity_min: 150.0

# --- clustering -----------------------------------------------------------------------------
cluster_tolerance: 0.08    # Euclidean clustering distance [m]
min_cluster_points: 6      # [-] (16 beams see the marker at 3 m with about 10 points)
max_cluster_points: 20000  # [-]

# --- shape tests per cluster ----------------------------------------------------------------
# A cluster must span max(min_height_extent, (z_max - z_min) - 2 rho dEl - height_slack) in height,
# rho its range, dEl = vertical_fov / (rings - 1) the beam spacing (rings from an organised cloud's
# height or the ring field, else `rings`): 0.34 m for an OS1-128 at 2 m, 0.17 m for 16 beams.
min_height_extent: 0.08    # absolute floor [m]
height_slack: 0.02         # [m]
vertical_fov: 0.7854       # LiDAR vertical field of view (OS1: 45 deg) [rad]
rings: 128                 # beams when the cloud does not tell [-]
height_tolerance: 0.06     # the cluster's z range may exceed [z_min, z_max] by this [m]
min_width_ratio: 0.6       # silhouette width >= ratio * 2 radius (thin poles, heavy occlusion) [-]
min_width_ratio_occluded: 0.3  # the same when an edge is hidden by a closer object (needs a prediction) [-]
width_tolerance: 0.04      # silhouette width <= 2 radius + this (vests, pillars, signs) [m]
radius_tolerance: 0.02     # |free-fit radius - radius| accepted (up to 3x when the fit is uncertain) [m]
radius_sigmas: 3.0         # ... widened to this many standard deviations of the fitted radius [-]
min_radius_test_points: 40 # fewer points (sparse beams, far marker): no radius test, width and height only [-]
max_residual_rms: 0.06     # RMS range residual of the fixed-radius fit [m]

# --- fit --------------------------------------------------------------------------------------
range_noise: 0.025         # LiDAR range standard deviation (OS1: 2.5 cm) [m]
huber_k: 1.5               # Huber threshold in range_noise units [-]
max_iterations: 50         # Gauss-Newton iterations [-]
min_position_std: 0.002    # floor added to the fit's covariance (model error) [m]

# --- occlusion and selection --------------------------------------------------------------
azimuth_resolution: 0.0061359  # LiDAR column spacing, 2 pi / 1024 [rad]
occlusion_margin: 0.15     # a return this much closer right beside a cluster's edge occludes it [m]
# With a prediction from /trolley/state (EKF), the candidate nearest to it within this gate is
# taken; partially occluded candidates are accepted only then. [m]
prediction_gate: 0.30
use_prediction: true
prediction_timeout: 0.5    # a state older (or newer) than this w.r.t. the cloud is ignored [s]

# --- a blind LiDAR ---------------------------------------------------------------------------
# The layout of each cloud is checked (trolley_common/cloud_layout.h), then a frame needs at least
# max(min_valid_points, min_valid_fraction x width x height) valid returns (finite, at least
# min_return_range from the sensor). A malformed or blind frame gives no marker (the EKF sees the
# marker go stale), a throttled ERROR ("LiDAR returned N of M points ...") and diagnostics ERROR.
min_valid_points: 1000     # [-] 0: no floor
min_valid_fraction: 0.2    # of width x height (organised clouds with missing returns as NaN/0) [-]
min_return_range: 0.1      # closer points are no returns (Ouster's zeros, a covered window) [m]

# --- diagnostics ---------------------------------------------------------------------------
miss_warn_frames: 3        # WARN after this many frames without the marker [-]
cloud_timeout: 1.0         # ERROR when no cloud arrived for this long [s]
