# trolley_ekf/EkfNodelet: asynchronous EKF of the two-robot trolley assembly.
# Loaded into the nodelet's private namespace by launch/include/ekf.launch.
# Units REP 103 (m, rad, s); frames REP 105. The assembly (l = kappa(N)) is read from
# /trolley/assembly (config/assembly.yaml), never from here.
#
# State x = [xL yL thL xF yF thF] (both rotation centres in `map`). Inputs and measurements:
#   /leader/odom, /follower/odom (nav_msgs/Odometry): twist.linear.x and twist.angular.z (in the
#       robot's base_link) drive the prediction; odometry covariance is ignored, the process
#       noise below models it instead.
#   /leader/localization/pose, /follower/localization/pose (PoseWithCovarianceStamped, `map_frame`):
#       x, y, yaw with the x/y/yaw block of the message covariance.
#   /trolley/marker (PoseWithCovarianceStamped, `follower_base_frame`): the leader's rotation
#       centre seen by the follower's LiDAR, z = R(thF)^T (pL - pF), with the x/y covariance block.
# Output: /trolley/state (trolley_msgs/AssemblyState) at `rate`, tf map -> assembly, /diagnostics.

# ---- ROS side ---------------------------------------------------------------------------------
# Output rate of /trolley/state and tf on ROS time [Hz]. The estimate is predicted to the
# publication time. Must be > 0.
rate: 50.0
# Frame of the localization poses and of the output. Poses in any other frame are dropped.
map_frame: map
# Child frame of the published tf: the assembly reference point (midpoint of the rotation
# centres, x toward the leader).
assembly_frame: assembly
# Frame of the marker measurement; markers in any other frame are dropped.
follower_base_frame: follower/base_link
# Publish tf map -> assembly (only once both robots are initialised).
publish_tf: true
# Measurements stamped more than this ahead of ROS time are dropped [s].
future_tolerance: 0.5

# ---- Timing and history -----------------------------------------------------------------------
# Longest single prediction step; longer intervals are split evenly [s].
max_prediction_step: 0.02
# How late a measurement may arrive and still be fused [s]. Late and out-of-order measurements
# are inserted at their stamp and the newer ones replayed, giving the in-order estimate
# (robot_localization's smoothing_lag_duration, but always on). Older ones are rejected.
history_length: 1.0
# Hard cap on stored events (about 130 events/s at the default rates).
max_history_events: 5000

# ---- Process noise ----------------------------------------------------------------------------
# Continuous-time densities per robot (independent of the prediction step):
#   Q = dt (diag(position, position, yaw) + G diag(q_v, q_w) G^T),  G = [cos th 0; sin th 0; 0 1]
#   q_v = linear + linear_per_speed2 v^2,  q_w = angular + angular_per_rate2 w^2 + angular_per_speed2 v^2
# so the uncertainty grows with speed (wheel slip). Example: at 0.5 m/s along-track sigma after
# 1 s without any measurement = sqrt(1e-5 + 4e-3 * 0.25) = 3.2 cm. All >= 0.
process_noise:
  position: 1.0e-5           # x/y diffusion at rest [m^2/s]
  yaw: 1.0e-5                # yaw diffusion at rest [rad^2/s]
  linear: 1.0e-5             # along-track density at rest [m^2/s]
  linear_per_speed2: 4.0e-3  # along-track density per (m/s)^2 [s]
  angular: 1.0e-5            # yaw-rate density at rest [rad^2/s]
  angular_per_rate2: 1.0e-2  # per (rad/s)^2 [s]
  angular_per_speed2: 4.0e-3 # per (m/s)^2 [rad^2 s/m^2]
  no_odometry: 0.1           # added to x, y [m^2/s] and yaw [rad^2/s] while a robot's odometry is stale

# ---- Gating -----------------------------------------------------------------------------------
# Mahalanobis gate on d^2 = nu^T S^-1 nu (robot_localization's *_rejection_threshold is the
# square root of this). Chi-square quantiles: 3 dof 99% 11.34, 99.9% 16.27; 2 dof 99% 9.21,
# 99.9% 13.82. Must be > 0.
pose_gate_chi2: 16.27
marker_gate_chi2: 13.82

# ---- Localization jumps -----------------------------------------------------------------------
# A localization jump = jump_confirmations consecutive gated poses of one robot whose innovations
# agree (within half the thresholds) and exceed jump_distance [m] or jump_yaw [rad]. The robot
# is then re-initialised from the measurement (cross-covariance dropped), counted in the
# "filter" diagnostic and logged. Isolated outliers stay rejected. No reset while the estimate
# is corroborated, i.e. the other robot's pose and the marker are fresh and accepted: then the
# jumped localization is the odd one out and stays rejected (the relative pose never follows
# one robot's relocalisation); status reports "<robot> pose gated N times in a row".
jump_distance: 0.3
jump_yaw: 0.5
jump_confirmations: 3
# A filter stuck against its own gate (this many consecutive agreeing gated poses, whatever their
# size) is re-initialised the same way. Must be >= jump_confirmations.
stuck_rejections: 20
# This many consecutive gated poses of one robot or markers are reported in /trolley/state.status
# (a gated marker makes it invalid when marker_required). A persistently gated marker means the
# follower's LiDAR contradicts both localizations; the filter then follows the localizations.
rejection_warning: 5

# ---- Staleness and validity -------------------------------------------------------------------
# A stream is stale when older than its timeout in ROS time (sim time: the clock of the simulated
# robots and of their watchdogs) [s]; status and diagnostics give its wall-clock age as well (since
# its last message arrived, plus that message's latency), so a producer starved by a simulation
# running faster than real time (wall age much smaller) is told apart from a dead one.
# /trolley/state.valid is false while a required stream is stale or missing, and `status` names it
# (e.g. "follower pose stale 0.62 s (wall 0.12 s)"). Stale odometry is dropped from the prediction
# (zero input, process_noise/no_odometry added), in stamp time: that is the motion model, replayed
# identically for late measurements.
# true: stale only when also older than the timeout on the wall clock (see trolley_ekf/staleness.h;
# measured harmful at 5x while the simulator's and the drivers' watchdogs run on sim time).
stale_on_both_clocks: false
pose_timeout: 0.5
odom_timeout: 0.5  # 25 periods at 50 Hz: tolerates scheduling gaps of a loaded computer (and of /clock)
marker_timeout: 0.5
# Poses are always required; odometry and the marker as configured. Without the marker the
# relative pose degrades to the localization accuracy, reported in `status` but still valid.
odom_required: true
marker_required: false
# Either robot's position std-dev beyond this makes the estimate invalid [m].
max_position_stddev: 0.25

# ---- Measurement covariance handling ----------------------------------------------------------
# Used instead of a reported covariance that is not positive definite (e.g. all zeros) [m], [rad].
default_pose_stddev_xy: 0.05
default_pose_stddev_yaw: 0.035
default_marker_stddev: 0.01
# Floors for reported std-devs, so an over-confident sensor cannot freeze the filter [m], [rad].
min_pose_stddev_xy: 0.001
min_pose_stddev_yaw: 0.001
min_marker_stddev: 0.001

# ---- Input sanity -----------------------------------------------------------------------------
# Odometry beyond these is rejected as invalid (as are NaN/inf anywhere) [m/s], [rad/s].
max_speed: 3.0
max_yaw_rate: 6.0
