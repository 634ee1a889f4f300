#ifndef TROLLEY_EKF_ASYNC_FILTER_H
#define TROLLEY_EKF_ASYNC_FILTER_H

/// @file async_filter.h
/// Asynchronous, time-stamped EKF of the two-robot assembly (no ROS, Eigen only).
///
/// Every input (odometry of either robot, either robot's localization pose, the marker) is an
/// event with a stamp [s]. Events are kept in stamp order for `history_length` seconds together
/// with the filter state after each; an event that arrives late (older than the newest one) is
/// inserted at its place and the events after it are replayed from the stored state, so the
/// estimate equals the one of in-order arrival. Odometry velocities are held (zero-order) until
/// the next odometry message of that robot, or dropped (zero input, extra noise) once older than
/// `odom_timeout`.
///
/// Robustness: non-finite values are rejected; covariances that are not positive definite are
/// replaced by the configured defaults; each update is gated on its Mahalanobis distance.
/// A localization jump (`jump_confirmations` consecutive gated poses of one robot whose
/// innovations agree and exceed `jump_distance` or `jump_yaw`) or a filter stuck against its
/// own gate (`stuck_rejections` consecutive agreeing gated poses) re-initialises that robot from
/// the measurement and is counted as a reset -- unless the estimate is corroborated: the other
/// robot's pose and the marker are both fresh and accepted. Then the jumped localization is the
/// odd one out (one AMCL relocalising wrongly) and stays rejected, so the relative pose the
/// planners need never follows a single robot's jump. Health reports per-sensor staleness and
/// poses or markers gated persistently (`rejection_warning`).

#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <string>

#include "trolley_common/param_table.h"
#include "trolley_common/staleness.h"
#include "trolley_ekf/tandem_model.h"

namespace trolley_ekf
{

// The two-clock staleness rule is shared with the NMPC (trolley_common/staleness.h).
using trolley::Age;
using trolley::Arrival;
using trolley::checkAge;
using trolley::ClockReading;
using trolley::Freshness;

/// The five input streams, in the order events with equal stamps are processed.
enum class Sensor : int
{
  kLeaderOdom = 0,
  kFollowerOdom = 1,
  kLeaderPose = 2,
  kFollowerPose = 3,
  kMarker = 4
};
constexpr int kSensorCount = 5;

/// "leader odom", "follower pose", "marker", ... (used in status strings and diagnostics).
const char* sensorName(Sensor s);

/// Filter parameters. Defaults match config/ekf.yaml.
struct EkfParams
{
  ProcessNoise process;                ///< process-noise densities
  double max_prediction_step{ 0.02 };  ///< longest single prediction step [s]
  double history_length{ 1.0 };        ///< how late a measurement may arrive and still be used [s]
  int max_history_events{ 5000 };      ///< hard cap of stored events [-]
  double pose_gate_chi2{ 16.27 };      ///< pose gate on d2 (3 dof; 16.27 = 99.9%) [-]
  double marker_gate_chi2{ 13.82 };    ///< marker gate on d2 (2 dof; 13.82 = 99.9%) [-]
  double jump_distance{ 0.3 };         ///< position innovation that counts as a localization jump [m]
  double jump_yaw{ 0.5 };              ///< yaw innovation that counts as a jump [rad]
  int jump_confirmations{ 3 };         ///< consecutive agreeing jumped poses before a reset [-]
  int stuck_rejections{ 20 };          ///< consecutive gated poses of one robot before a reset [-]
  int rejection_warning{ 5 };          ///< consecutive gated poses/markers reported in the health status [-]
  /// A stream is stale (health(), diagnostics) when older than its timeout (staleness.h: ROS time,
  /// or with stale_on_both_clocks also the wall clock); the prediction drops odometry older than
  /// odom_timeout in stamp time.
  double pose_timeout{ 0.5 };               ///< a pose stream older than this is stale [s]
  double odom_timeout{ 0.2 };               ///< odometry older than this is stale (input dropped) [s]
  double marker_timeout{ 0.5 };             ///< the marker older than this is stale [s]
  bool stale_on_both_clocks{ false };       ///< staleness.h: also require the wall-clock age beyond the timeout
  bool odom_required{ true };               ///< stale odometry makes the estimate invalid
  bool marker_required{ false };            ///< stale marker makes the estimate invalid
  double max_position_stddev{ 0.25 };       ///< larger position std-dev of either robot -> invalid [m]
  double default_pose_stddev_xy{ 0.05 };    ///< used when a pose covariance is unusable [m]
  double default_pose_stddev_yaw{ 0.035 };  ///< [rad]
  double default_marker_stddev{ 0.01 };     ///< used when a marker covariance is unusable [m]
  double min_pose_stddev_xy{ 0.001 };       ///< floor added to tiny reported pose std-devs [m]
  double min_pose_stddev_yaw{ 0.001 };      ///< [rad]
  double min_marker_stddev{ 0.001 };        ///< [m]
  double max_speed{ 3.0 };                  ///< odometry |v| beyond this is rejected [m/s]
  double max_yaw_rate{ 6.0 };               ///< odometry |w| beyond this is rejected [rad/s]

  /// Throws std::invalid_argument (trolley::ParamError) naming the first bad parameter:
  /// ekfParamTable().check() plus the cross-field rules.
  void validate() const;
};

/// The table of EkfParams (key, member, unit, doc, bounds; keys of config/ekf.yaml), src/ekf_params.cpp.
const trolley::ParamTable<EkfParams>& ekfParamTable();

/// What happened to one event.
enum class Outcome
{
  kAccepted,         ///< fused (or odometry input taken)
  kInitialized,      ///< first pose of a robot: its block set from the measurement
  kReset,            ///< jump or stuck filter: robot re-initialised from the measurement
  kRejectedInvalid,  ///< NaN/inf, out-of-range value or unusable numbers
  kRejectedGate,     ///< Mahalanobis gate
  kRejectedTooOld,   ///< older than the history
  kNotReady          ///< marker before both robots are initialised (kept for replay)
};

const char* outcomeName(Outcome o);

/// Result of adding one measurement.
struct AddResult
{
  Outcome outcome{ Outcome::kAccepted };
  double mahalanobis2{ 0.0 };  ///< d2 of the update (0 when none) [-]
  bool replayed{ false };      ///< arrived late: later events were replayed
  std::string reason;          ///< human-readable detail for rejections and resets
};

/// Per-sensor counters (counted when an event arrives, not again on replay).
struct SensorStats
{
  std::uint64_t received{ 0 };
  std::uint64_t accepted{ 0 };
  std::uint64_t rejected_invalid{ 0 };
  std::uint64_t rejected_gate{ 0 };
  std::uint64_t rejected_old{ 0 };
  std::uint64_t replays{ 0 };
  double last_stamp{ -std::numeric_limits<double>::infinity() };  ///< newest valid stamp [s]
  ClockReading last_arrival;  ///< both clocks when the message with last_stamp arrived (NaN: not given)
  double last_mahalanobis2{ 0.0 };
  bool ever_received() const { return std::isfinite(last_stamp); }
};

/// The estimate at one time.
struct Estimate
{
  double stamp{ 0.0 };                           ///< [s]
  Vector6d x{ Vector6d::Zero() };                ///< [xL yL thL xF yF thF]
  Matrix6d P{ Matrix6d::Identity() };            ///< covariance
  Eigen::Vector4d u{ Eigen::Vector4d::Zero() };  ///< [vL wL vF wF] in use (zero when stale)
  bool initialized{ false };                     ///< both robots initialised
};

/// Validity of the estimate at a time, with the reason when invalid.
struct Health
{
  bool valid{ false };
  std::string status;  ///< reasons separated by "; " (empty when all fine); warnings also when valid
};

/// A reset of one robot's block (jump or stuck filter).
struct ResetRecord
{
  double stamp{ 0.0 };  ///< [s]
  Robot robot{ Robot::kLeader };
  double distance{ 0.0 };  ///< position innovation at the reset [m]
  double yaw{ 0.0 };       ///< yaw innovation [rad]
};

/// The asynchronous EKF with history and replay.
class AsyncFilter
{
public:
  /// Throws std::invalid_argument when params are invalid.
  explicit AsyncFilter(const EkfParams& params = EkfParams());

  /// Odometry of one robot: forward speed v [m/s] and yaw rate omega [rad/s] in its base_link.
  /// `arrival`: both clocks when the message arrived (for the two-clock staleness rule; default:
  /// unknown, staleness then in ROS time only). The same for the other inputs.
  AddResult addOdometry(double stamp, Robot robot, double v, double omega, const ClockReading& arrival = {});
  /// Localization pose of one robot in map: [x y yaw] ([m], [rad]) with its 3x3 covariance.
  AddResult addPose(double stamp, Robot robot, const Eigen::Vector3d& z, const Eigen::Matrix3d& covariance,
                    const ClockReading& arrival = {});
  /// Marker: leader rotation centre in follower/base_link [m] with its 2x2 covariance.
  AddResult addMarker(double stamp, const Eigen::Vector2d& z, const Eigen::Matrix2d& covariance,
                      const ClockReading& arrival = {});

  /// The estimate predicted to `stamp` (or the newest event's time when `stamp` is earlier).
  Estimate estimate(double stamp) const;
  /// Validity at `now`: initialisation, staleness of required sensors (two-clock rule,
  /// staleness.h), covariance size.
  Health health(const ClockReading& now) const;
  /// The same with ROS time only [s].
  Health health(double now) const { return health(ClockReading{ now, std::numeric_limits<double>::quiet_NaN() }); }
  /// Age of one input stream at `now` against its timeout (meaningless before ever_received()).
  Age age(Sensor s, const ClockReading& now) const;
  /// The timeout of one input stream [s].
  double timeout(Sensor s) const;

  const SensorStats& stats(Sensor s) const { return stats_[static_cast<int>(s)]; }
  /// Number of resets of each robot so far (in the current history's view).
  int resetCount(Robot r) const;
  /// Consecutive gated marker measurements up to now (0 after an accepted one).
  int markerRejectionStreak() const { return current().marker_rejection_streak; }
  /// Consecutive gated poses of one robot up to now (0 after an accepted one).
  int poseRejectionStreak(Robot r) const { return current().rejection_streak[static_cast<int>(r)]; }
  /// The most recent reset, if any (resetCount() > 0).
  const ResetRecord& lastReset() const;
  /// Time of the newest processed event [s] (-inf before the first).
  double time() const;
  std::size_t historySize() const { return history_.size(); }
  const EkfParams& params() const { return params_; }

  /// Forgets everything (e.g. when ROS time jumps backwards).
  void reset();

private:
  struct Event
  {
    double stamp{ 0.0 };
    Sensor sensor{ Sensor::kLeaderOdom };
    Eigen::Vector3d z{ Eigen::Vector3d::Zero() };
    Eigen::Matrix3d R{ Eigen::Matrix3d::Zero() };
  };

  struct State
  {
    double t{ -std::numeric_limits<double>::infinity() };
    Vector6d x{ Vector6d::Zero() };
    Matrix6d P{ Matrix6d::Identity() };
    Eigen::Vector4d u{ Eigen::Vector4d::Zero() };
    std::array<double, 2> u_stamp{ { -std::numeric_limits<double>::infinity(),
                                     -std::numeric_limits<double>::infinity() } };
    std::array<bool, 2> init{ { false, false } };
    std::array<int, 2> rejection_streak{ { 0, 0 } };
    std::array<Eigen::Vector3d, 2> streak_innovation{ { Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero() } };
    std::array<int, 2> resets{ { 0, 0 } };
    int marker_rejection_streak{ 0 };
    std::array<double, 2> pose_accept_stamp{ { -std::numeric_limits<double>::infinity(),
                                               -std::numeric_limits<double>::infinity() } };
    double marker_accept_stamp{ -std::numeric_limits<double>::infinity() };
    ResetRecord last_reset;
  };

  struct Entry
  {
    Event event;
    State after;
  };

  AddResult add(const Event& e, const ClockReading& arrival);
  void predictTo(State& s, double t) const;
  AddResult apply(State& s, const Event& e) const;
  AddResult applyPose(State& s, const Event& e) const;
  const State& current() const { return history_.empty() ? base_ : history_.back().after; }
  void prune();

  EkfParams params_;
  State base_;                 ///< the state before the first stored event
  std::deque<Entry> history_;  ///< events in stamp order with the state after each
  std::array<SensorStats, kSensorCount> stats_;
};

}  // namespace trolley_ekf

#endif  // TROLLEY_EKF_ASYNC_FILTER_H
