#ifndef TROLLEY_HYBRID_ASTAR_HYBRID_ASTAR_H
#define TROLLEY_HYBRID_ASTAR_HYBRID_ASTAR_H

/// @file hybrid_astar.h
/// Hybrid A* for the whole assembly as an ompl::base::Planner (no ROS).
///
/// Search over cells of xy_resolution x xy_resolution x (2 pi / heading_bins) with motion
/// primitives of the virtual vehicle (assembly_state_space.h): steer pairs (phiL, phiF) sampled
/// uniformly in [-max_steer, max_steer]^2 (including crab motions phiL = phiF), constant speed,
/// arcs at least one cell diagonal long and long enough to leave the heading bin at full steer.
/// Cost = arc length x (1 + steer, crab and steer-change penalties), x reverse_penalty backwards.
/// Heuristic = max(Dubins/Reeds-Shepp distance ignoring obstacles, 2D Dijkstra distance on the
/// search grid with obstacles), the Dijkstra field cached per goal cell and grown lazily.
/// Analytic expansion: a Dubins (forward only, the default) or Reeds-Shepp curve of turning radius
/// l / (2 tan max_steer) to the goal, tried when shorter than analytic_max_length. The result is
/// shortcut with curvature-feasible curves (smoothing), resampled every waypoint_spacing and
/// re-verified; every state the planner emits passed the StateValidityChecker. With reverse, every
/// direction change (cusp) is a waypoint and no chord spans one (README "Reverse manoeuvres").

#include <chrono>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <ompl/base/Planner.h>
#include <ompl/base/StateValidityChecker.h>

#include "trolley_hybrid_astar/assembly_state_space.h"
#include "trolley_hybrid_astar/collision_checker.h"
#include "trolley_hybrid_astar/dijkstra_heuristic.h"
#include "trolley_hybrid_astar/dubins_guard.h"
#include "trolley_hybrid_astar/planner_params.h"

namespace trolley_hybrid_astar
{

/// StateValidityChecker backed by GridCollisionChecker (the footprint at the state).
class AssemblyValidityChecker : public ompl::base::StateValidityChecker
{
public:
  AssemblyValidityChecker(const ompl::base::SpaceInformationPtr& si,
                          std::shared_ptr<const GridCollisionChecker> checker);
  bool isValid(const ompl::base::State* state) const override;
  /// Distance of the reference point to the nearest obstacle minus the inscribed radius [m].
  double clearance(const ompl::base::State* state) const override;

private:
  std::shared_ptr<const GridCollisionChecker> checker_;
};

/// Why the last solve() did not return a path.
enum class SearchFailure
{
  NONE,
  INVALID_START,     ///< no start or start state invalid
  INVALID_GOAL,      ///< goal state invalid
  UNSUPPORTED_GOAL,  ///< goal is not an ompl::base::GoalState
  UNREACHABLE,       ///< 2D relaxation proves the goal unreachable (fast)
  EXHAUSTED,         ///< every reachable search cell expanded
  TIMEOUT,           ///< termination condition fired
  EXPANSION_LIMIT    ///< max_expansions reached
};

/// Statistics of the last solve().
struct SearchStats
{
  SearchFailure failure{ SearchFailure::NONE };
  std::string message;
  int expansions{ 0 };
  int analytic_attempts{ 0 };
  bool analytic_success{ false };
  bool smoothed{ false };
  double blend_window{ 0.0 };  ///< window of the curvature blending applied [m]; 0: none
  int refined_segments{ 0 };   ///< waypoint chords that kept the dense samples (chord not valid)
  double search_ms{ 0.0 };
  double postprocess_ms{ 0.0 };
  std::vector<Pose2> raw_path;  ///< densely sampled search result before smoothing
};

class HybridAStar : public ompl::base::Planner
{
public:
  /// @param si space information whose state space is an AssemblyStateSpace
  /// @param env the grid (for the 2D heuristic); validity always goes through si's checker
  HybridAStar(const ompl::base::SpaceInformationPtr& si, std::shared_ptr<const GridCollisionChecker> env,
              const PlannerParams& params);
  ~HybridAStar() override;

  using ompl::base::Planner::solve;
  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
  void setup() override;
  void clear() override;
  void getPlannerData(ompl::base::PlannerData& data) const override;

  const SearchStats& lastStats() const { return stats_; }
  /// Drops the cached 2D Dijkstra field (the next solve() starts it afresh).
  void clearHeuristicCache();
  const PlannerParams& params() const { return params_; }
  /// Turning radius used by the analytic expansion [m].
  double turningRadius() const { return min_radius_; }

private:
  struct Primitive
  {
    double phi_leader, phi_follower;
    bool reverse;
    double length;               ///< [m]
    double cost;                 ///< base cost without steer change [-]
    std::vector<Pose2> samples;  ///< local displacements along the arc, last = end
    std::vector<Pose2> back;     ///< the same arc driven backwards in time (the predecessor's side)
  };
  struct Node
  {
    Pose2 pose;
    double g;
    int parent;
    int primitive;  ///< index into primitives_, -1 for the start
    int bin;
    bool closed;
  };

  int binOf(const Pose2& p) const;
  bool motionValid(const Pose2& from, const Primitive& prim, ompl::base::State* scratch) const;
  double heuristic(const Pose2& p, const ompl::base::State* goal, ompl::base::State* scratch);
  /// False when the Dubins space must not be evaluated for a -> b (see dubinsNumericallySafe).
  bool curveSafe(const Pose2& a, const Pose2& b, double radius) const;
  /// Samples (collision-checked when `check`) of the curve from -> to appended to `out`; false when
  /// a sample collides or the (Reeds-Shepp) curve has more than `max_cusps` direction changes (-1: any).
  bool curveSamples(const ompl::base::StateSpacePtr& curve, const Pose2& from, const Pose2& to, double radius,
                    std::vector<Pose2>& out, bool check, int max_cusps = -1) const;
  std::vector<Pose2> smooth(const std::vector<Pose2>& dense) const;
  /// Waypoints every waypoint_spacing of arc, last = dense.back(); `segment` (optional): for each
  /// waypoint the index i of the dense segment (dense[i], dense[i + 1]] it lies on.
  std::vector<Pose2> resample(const std::vector<Pose2>& dense, std::vector<std::size_t>* segment = nullptr) const;
  /// resample(), with the dense samples kept between two waypoints whose chord is not valid.
  std::vector<Pose2> resampleVerified(const std::vector<Pose2>& dense);
  bool verifyLinear(const std::vector<Pose2>& path) const;
  /// Every motion between consecutive waypoints within the steer limit (recovered steers).
  bool steersWithinLimit(const std::vector<Pose2>& path) const;
  void buildPrimitives();
  /// Backward flood from `goal` over the search lattice (the primitives driven backwards in time):
  /// the number of lattice poses from which the goal can be reached when the flood runs out within
  /// `cap` poses (the goal is enclosed: no search can reach it), -1 when it does not or when it
  /// reaches the bin `start_bin` of the start.
  int enclosedGoalPoses(const Pose2& goal, int start_bin, int cap, ompl::base::State* scratch) const;

  std::shared_ptr<const GridCollisionChecker> env_;
  PlannerParams params_;
  const AssemblyStateSpace* space_{ nullptr };
  double min_radius_{ 1.0 };
  ompl::base::StateSpacePtr curve_;         ///< Dubins or Reeds-Shepp at min_radius_
  ompl::base::StateSpacePtr smooth_curve_;  ///< same at the preferred smoothing radius
  std::vector<Primitive> primitives_;
  std::unique_ptr<DijkstraHeuristic> dijkstra_;
  int cw_{ 0 }, ch_{ 0 };
  std::vector<int32_t> bin_node_;
  std::vector<Node> nodes_;
  SearchStats stats_;
};

}  // namespace trolley_hybrid_astar

#endif  // TROLLEY_HYBRID_ASTAR_HYBRID_ASTAR_H
