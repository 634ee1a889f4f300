#ifndef TROLLEY_FSA_PROTECTIVE_FIELDS_H
#define TROLLEY_FSA_PROTECTIVE_FIELDS_H

/// @file protective_fields.h
/// Protective and warning fields around the whole assembly (not in the paper; in the manner of the
/// protective fields of driverless industrial trucks, ISO 3691-4). Plain C++ (trolley_common's
/// header-only assembly geometry, no ROS).
///
/// The assembly's bodies are the leader's and the follower's chassis footprints (rectangles centred on
/// each rotation centre, x along the robot's heading) and the stack, a rectangle along the segment
/// follower -> leader extended by the overhang beyond each rotation centre, as wide as a trolley
/// (trolley::AssemblyParams::robotBox(), stackBox()). The fields are grown along the area these bodies
/// sweep over the next `horizon` seconds: the NMPC's predicted plans when fresh, else the current
/// velocities extrapolated as unicycles. A disc (a tracked person: centre, radius) is measured by the
/// smallest edge-to-edge distance to any body at any sample of that sweep:
///   d < protective distance            -> PROTECTIVE field: coordinated stop;
///   protective <= d < warning distance -> WARNING field: speed scale rising linearly from
///                                         warning_min_speed_scale at the protective border to 1 at
///                                         the warning border;
///   otherwise                          -> NONE.
/// A disc already in a field leaves it only `hysteresis` beyond the border.

#include <string>
#include <vector>

#include "trolley_common/assembly.h"

namespace trolley_fsa
{

/// A planar pose [m, m, rad].
struct Pose2
{
  double x{ 0.0 };
  double y{ 0.0 };
  double theta{ 0.0 };
};

/// The bodies of the assembly (from /trolley/assembly).
struct BodyGeometry
{
  trolley::Box robot{ -0.30, 0.30, -0.25, 0.25 };  ///< each chassis in its base_link frame [m]
  double stack_half_width{ 0.28 };                 ///< half the trolley width [m]
  double stack_overhang{ 0.10 };                   ///< stack extent beyond each rotation centre [m]

  /// From the shared assembly parameters (robotBox(), trolley width, stack overhang).
  static BodyGeometry fromAssembly(const trolley::AssemblyParams& a);

  /// Throws std::invalid_argument naming the first bad value.
  void validate() const;
};

/// The assembly at one instant of the sweep.
struct AssemblySample
{
  double t{ 0.0 };  ///< time from now [s]
  Pose2 leader;     ///< leader rotation centre and heading [m, m, rad]
  Pose2 follower;   ///< follower rotation centre and heading [m, m, rad]
};

/// Which body, and which part of it, is nearest to a disc.
enum class Body : unsigned char
{
  kLeader = 0,
  kFollower = 1,
  kStack = 2
};
enum class Part : unsigned char
{
  kFront = 0,  ///< the edge ahead (for the stack: its leader end)
  kRear = 1,   ///< the edge behind (for the stack: its follower end)
  kSide = 2    ///< a lateral edge
};

/// "the follower's side", "the leader's front", "the stack's side", "the stack's leader end", ...
std::string bodyPartName(Body body, Part part);

/// Distance of a disc to a swept body set.
struct BodyDistance
{
  double distance{ 0.0 };  ///< edge-to-edge distance, 0 when touching or overlapping [m]
  Body body{ Body::kLeader };
  Part part{ Part::kSide };
  double t{ 0.0 };      ///< time of the sweep sample where it is smallest (0 = current footprint) [s]
  bool valid{ false };  ///< false when the sweep is empty or the disc is not finite
};

/// Distance from the point (px, py) to the rectangle `box` placed at `pose` (box in the pose's frame),
/// 0 inside [m]; `part` receives the edge the nearest point lies on.
double boxDistance(const trolley::Box& box, const Pose2& pose, double px, double py, Part& part);

/// Densifies a sequence of samples so that between neighbours each rotation centre moves at most
/// `max_step` [m] and each heading turns at most `max_turn` [rad] (linear interpolation, headings
/// along the shorter arc). max_step, max_turn > 0.
std::vector<AssemblySample> densify(const std::vector<AssemblySample>& samples, double max_step, double max_turn);

/// The sweep of the next `horizon` seconds from a predicted plan: plan pose k is at time times[k]
/// after the plan's stamp (increasing), and `age` [s] has passed since that stamp. Returns `current`
/// at t = 0 followed by the plan between age and age + horizon (interpolated at both ends; poses
/// before age are gone), densified. Empty plans give just `current`.
std::vector<AssemblySample> sweepFromPlan(const AssemblySample& current, const std::vector<Pose2>& leader_plan,
                                          const std::vector<Pose2>& follower_plan, const std::vector<double>& times,
                                          double age, double horizon, double max_step, double max_turn);

/// The sweep of the next `horizon` seconds extrapolated from the current velocities, each robot an
/// exact unicycle (v [m/s], omega [rad/s]), densified.
std::vector<AssemblySample> sweepFromVelocity(const AssemblySample& current, double v_leader, double omega_leader,
                                              double v_follower, double omega_follower, double horizon, double max_step,
                                              double max_turn);

/// Smallest distance of the disc (centre px, py [m], radius [m], negative taken as 0) to the three
/// bodies over all samples of the sweep. Ties keep the earliest sample (the current footprint first).
/// With a velocity (vx, vy) [m/s] the disc is also taken where it will be at each sample's time
/// (p + v t, the speed capped at 2.5 m/s, non-finite as 0) and the smaller distance counts: a person
/// walking into the assembly's side enters the field while still a step away.
BodyDistance distanceToSweep(const BodyGeometry& geometry, const std::vector<AssemblySample>& sweep, double px,
                             double py, double radius, double vx = 0.0, double vy = 0.0);

/// True when the disc is behind the assembly's tail (nearest to the follower's rear or the stack's
/// follower end) and the sweep does not bring the assembly any nearer (the distance is smallest on
/// the current footprint, t = 0). Going forward, such an obstacle can only be hit by walking into it;
/// counting it would let a person queueing behind a stopped assembly hold it forever. Reversing, the
/// sweep moves the tail toward it (the distance is smallest later), so it counts.
bool behindTheTail(const BodyDistance& d);

/// Field occupancy of one obstacle.
enum class Field : unsigned char
{
  kNone = 0,
  kWarning = 1,
  kProtective = 2
};

/// "no field", "warning field", "protective field".
const char* fieldName(Field f);

/// The field distances (a part of SelectorParams, validated there).
struct FieldLimits
{
  double protective{ 0.4 };       ///< protective field: closer than this -> stop [m]
  double warning{ 1.0 };          ///< warning field: closer than this -> reduced speed [m]
  double hysteresis{ 0.1 };       ///< an obstacle in a field leaves it only this far beyond its border [m]
  double min_speed_scale{ 0.3 };  ///< speed scale at the protective border, rising to 1 at warning [-]
};

/// Field of an obstacle at distance d [m] given its previous field (hysteresis).
Field classifyField(double d, Field previous, const FieldLimits& limits);

/// Speed scale for an obstacle at distance d [m] in the warning field: min_speed_scale at the
/// protective border rising linearly to 1 at the warning border, clamped to [min_speed_scale, 1].
double warningSpeedScale(double d, const FieldLimits& limits);

}  // namespace trolley_fsa

#endif  // TROLLEY_FSA_PROTECTIVE_FIELDS_H
