# Estimated (EKF) or true (simulator) state of the two-robot trolley assembly.
# Poses are those of each robot's rotation centre (= its passive gripper joint), REP 103 units.
Header header                  # frame_id: map; stamp: time the estimate refers to

geometry_msgs/Pose2D leader    # leader rotation centre in `map` [m, m, rad]
geometry_msgs/Pose2D follower  # follower rotation centre in `map` [m, m, rad]
geometry_msgs/Pose2D reference # assembly reference point: midpoint of the two rotation centres,
                               # theta = atan2(yL - yF, xL - xF) (x toward the leader) [m, m, rad]

# Covariance of [xL yL thL xF yF thF], row-major 6x6 [m^2, m*rad, rad^2]. All zero for ground truth.
float64[36] covariance

float64 v_leader               # leader forward speed from odometry [m/s]
float64 omega_leader           # leader yaw rate from odometry [rad/s]
float64 v_follower             # follower forward speed from odometry [m/s]
float64 omega_follower         # follower yaw rate from odometry [rad/s]

float64 l                      # nominal rotation-centre distance kappa(N) of the stack [m]
float64 r                      # current distance |pL - pF| [m]
float64 e_p                    # r - l: stretch (>0) or compression (<0) of the stack [m]
float64 phi_leader             # bearing thL - atan2(yL - yF, xL - xF), wrapped to (-pi, pi] [rad]
float64 phi_follower           # bearing thF - atan2(yL - yF, xL - xF), wrapped to (-pi, pi] [rad]

bool valid                     # false until every required sensor has been received, or when stale
string status                  # human-readable reason when not valid (e.g. "leader pose stale 0.6 s")
