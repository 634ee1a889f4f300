#ifndef TROLLEY_OBSTACLE_DETECT_TRACKER_H
#define TROLLEY_OBSTACLE_DETECT_TRACKER_H

/// @file tracker.h
/// Multi-target tracker for ground-plane obstacles: one constant-velocity Kalman filter per track,
/// greedy global-nearest-neighbour association inside a gate, and birth/death rules. Eigen only.
///
/// Model (per track), state s = [x y vx vy] in the map frame [m, m/s]:
///   s_{k+1} = F s_k + w,  F = [I dt*I; 0 I],  w ~ N(0, Q), Q = white-acceleration noise with
///   spectral density sigma_a^2 (Q = sigma_a^2 [dt^3/3 I, dt^2/2 I; dt^2/2 I, dt I]);
///   z_k = H s_k + v,  H = [I 0],  v ~ N(0, sigma_z^2 I).
/// Still / static: a person-like track is still while its filtered speed is <= still_speed and it
/// stays within still_radius of where it came to rest; any other track while it stays within
/// still_radius + still_size_factor x its radius of that place (its centroid jumps with the view;
/// its Kalman speed is no measure). A non-person track still for longer than static_time is
/// static (an unmapped object: the map background is removed before clustering).
/// Inheritance: when a confirmed, non-person track that was still dies (missed frames), its resting
/// place is remembered for inherit_time; a track born there (within still_radius) from a detection
/// that is not person-like and of a similar radius (within still_radius) takes over its still time,
/// so a parked object whose track is lost for a moment stays static. A person-like detection on such
/// a track cancels what it inherited (its still time restarts): a person never becomes static by it.
/// Extent: a static track is reported as the box enclosing every detection since it came to rest
/// (centre, radius = the box's half diagonal; the cluster radius only for detections without an
/// extent): the visible faces of a parked cart change as the assembly drives past, and the disc of
/// the face seen last stuck out of the cart into the passage (the planner found no way around).
/// The box grows only by what is plausibly the same object: a detection whose extent (a centroid
/// only: its disc) is within static_join of it, the union no longer than max_static_size on either
/// side. A static track is not associated with anything else (it coasts; the other cluster gets a
/// track of its own); a track not static yet ignores it for its box, or restarts its still time
/// when its centroid also left the still circle. A new face of a still object (its centroid leaves the still circle, its
/// extent adjacent to the box) moves the resting place and keeps the still time, so a cart stays
/// static while the assembly drives along it. Where the assembly is (setClearance: distance to its
/// footprint), the object is not: the reported disc is shrunk to stay static_clearance off it (down
/// to the box's inscribed half side), so the disc of a large box never swallows the passing assembly.

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "trolley_common/param_table.h"

namespace trolley_obstacle_detect
{

/// One clustered detection on the ground plane (map frame).
struct Detection
{
  double x{ 0.0 };            ///< centroid [m]
  double y{ 0.0 };            ///< [m]
  double radius{ 0.0 };       ///< enclosing circle radius [m]
  bool person_like{ false };  ///< the cluster's size and height fit a person
  /// Axis-aligned extent of the cluster's points in the map frame [m]; NaN: the centroid only.
  double min_x{ NAN }, min_y{ NAN }, max_x{ NAN }, max_y{ NAN };
};

/// Tracker parameters (SI units).
struct TrackerParams
{
  double gate{ 0.8 };                 ///< max distance detection <-> predicted track for association [m]
  double sigma_accel{ 1.5 };          ///< process noise: white acceleration [m/s^2]
  double sigma_meas{ 0.08 };          ///< measurement noise of a cluster centroid [m]
  double initial_speed_sigma{ 1.0 };  ///< initial velocity uncertainty of a new track [m/s]
  int confirm_hits{ 2 };              ///< hits before a tentative track is confirmed (and published) [-]
  int max_misses{ 5 };                ///< a confirmed track dies after this many consecutive misses [-]
  int publish_max_misses{ 2 };        ///< confirmed tracks are reported while missed at most this often [-]
  double max_dt{ 1.0 };               ///< a gap longer than this between frames restarts tracking [s]
  double class_smoothing{ 0.3 };      ///< EMA weight of the newest person-like vote [-]
  double static_time{ 3.0 };          ///< a non-person track still for longer than this is static [s]
  double still_speed{ 0.5 };          ///< "still": filtered speed at most this [m/s] ...
  double still_radius{ 0.25 };        ///< ... and within this of where it came to rest [m]
  double still_size_factor{ 0.3 };    ///< non-person tracks: still within still_radius + this x radius, any speed [-]
  double inherit_time{ 3.0 };         ///< a still track's place is remembered this long after it died; 0: off [s]
  double static_join{ 0.3 };          ///< a still object's box grows by detections within this of it [m]
  double max_static_size{ 2.5 };      ///< ... up to this side length (else its still time restarts) [m]
  double static_clearance{ 0.25 };    ///< a static disc stays this far off the assembly (setClearance) [m]

  /// Throws std::invalid_argument naming the first bad parameter (trackerParamTable().check() plus
  /// publish_max_misses <= max_misses).
  void validate() const;
};

/// The table of TrackerParams (config/obstacles.yaml `tracker/`, without the prefix).
const trolley::ParamTable<TrackerParams>& trackerParamTable();

/// A track as reported.
struct Track
{
  std::uint32_t id{ 0 };
  double x{ 0.0 }, y{ 0.0 };    ///< [m]
  double vx{ 0.0 }, vy{ 0.0 };  ///< [m/s]
  double radius{ 0.0 };         ///< smoothed radius [m]
  double person_score{ 0.0 };   ///< EMA of person-like votes in [0, 1]
  double confidence{ 0.0 };     ///< [0, 1]
  int hits{ 0 };                ///< total associated detections
  int misses{ 0 };              ///< consecutive frames without a detection
  bool confirmed{ false };
  double still_time{ 0.0 };  ///< time the track has stayed still (still_speed, still_radius) [s]
  bool is_static{ false };   ///< not person-like and still for longer than static_time
  double position_covariance[4]{ 0.0, 0.0, 0.0, 0.0 };  ///< 2x2 row-major of the Kalman P [m^2]
  double velocity_covariance[4]{ 0.0, 0.0, 0.0, 0.0 };  ///< 2x2 row-major of the Kalman P [m^2/s^2]
};

/// Obstacle class of a track (values of trolley_msgs/Obstacle CLASS_*).
enum class TrackClass : std::uint8_t
{
  kUnknown = 0,
  kPerson = 1,
  kStatic = 2
};
/// Person-like tracks (person_score >= 0.5) stay kPerson even when standing still (a person
/// standing in the aisle is the behaviour selector's business); other tracks still for longer than
/// static_time are kStatic (the detector only tracks what is not in the map); else kUnknown.
TrackClass classify(const Track& t);

/// The tracker. update() once per LiDAR frame, in time order.
class Tracker
{
public:
  explicit Tracker(const TrackerParams& params = TrackerParams());

  void setParams(const TrackerParams& params);  ///< validated; throws std::invalid_argument
  const TrackerParams& params() const { return params_; }
  void reset();

  /// Predicts every track to `stamp` [s], associates `detections`, updates, spawns and kills tracks.
  void update(double stamp, const std::vector<Detection>& detections);

  /// Confirmed tracks missed at most publish_max_misses times in a row.
  std::vector<Track> reported() const;
  /// Every live track (tentative ones included).
  std::vector<Track> all() const;

  /// Distance [m] from a map point to the assembly's footprint (<= 0 on it), used when reporting
  /// static boxes; empty (the default): no assembly known, boxes unbounded by it.
  using ClearanceFn = std::function<double(double x, double y)>;
  void setClearance(ClearanceFn fn) { clearance_ = std::move(fn); }

private:
  struct Filter
  {
    Track t;
    Eigen::Vector4d s;
    Eigen::Matrix4d P;
    double rest_x{ 0.0 }, rest_y{ 0.0 };  ///< where the track came to rest [m]
    double still_since{ 0.0 };            ///< stamp since when it is still [s]
    bool inherited{ false };              ///< still_since taken over from a dead track
    double box[4]{ 0.0, 0.0, 0.0, 0.0 };  ///< extent of the detections since still_since (min x, y, max x, y) [m]
    bool box_extent{ false };             ///< every detection in the box came with its extent
  };
  /// The resting place of a dead, still, non-person track (inheritance).
  struct Ghost
  {
    double x, y, radius, still_since, died;
    double box[4];
    bool box_extent;
  };
  /// Remembers f (dying at `stamp`) when it qualifies.
  void remember(const Filter& f, double stamp);
  /// A new track f born at `stamp` from z takes over a matching ghost's still time.
  void inherit(Filter& f, const Detection& z, double stamp);
  /// Restarts f's still time at `stamp` at its current position (or z's when moving fast).
  void restartStill(Filter& f, const Detection& z, double stamp, bool slow);
  /// The box of a still object may take z: z's extent within static_join of it, the union within max_static_size.
  bool joins(const Filter& f, const Detection& z) const;
  Track snapshot(const Filter& f) const;

  TrackerParams params_;
  std::vector<Filter> filters_;
  std::vector<Ghost> ghosts_;
  ClearanceFn clearance_;
  std::uint32_t next_id_{ 1 };
  double last_stamp_{ 0.0 };
  bool have_stamp_{ false };
};

}  // namespace trolley_obstacle_detect

#endif  // TROLLEY_OBSTACLE_DETECT_TRACKER_H
