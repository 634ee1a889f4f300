/// @file selector_harness.h
/// Test harness of the behavior selector (simulated time, one assembly straight along +x), shared by
/// test_behavior_selector.cpp and test_passing.cpp.
#ifndef TROLLEY_FSA_TEST_SELECTOR_HARNESS_H
#define TROLLEY_FSA_TEST_SELECTOR_HARNESS_H

#include <cmath>
#include <cstdint>

#include "trolley_fsa/behavior_selector.h"

namespace
{
using trolley_fsa::BehaviorSelector;
using trolley_fsa::Decision;
using trolley_fsa::Mode;
using trolley_fsa::ObstacleInput;
using trolley_fsa::SelectorInput;
using trolley_fsa::SelectorParams;

constexpr double kDt = 0.1;  // behavior rate 10 Hz [s]
constexpr std::uint8_t kPerson = 1;

// The assembly: leader at the origin, follower 1.6 m behind on -x, so "ahead" is +x.
// Obstacle positions used throughout (all within rho_max = 4 m of the leader).
constexpr double kFrontX = 2.0, kFrontY = 0.0;  // delta = pi: O1
constexpr double kSideX = 0.0, kSideY = 2.0;    // delta = pi/2: O2
constexpr double kFarX = 8.0, kFarY = 0.0;      // beyond rho_max: not in O

class Harness
{
public:
  explicit Harness(const SelectorParams& p = SelectorParams()) : fsa(p)
  {
    in.have_obstacles = true;
    in.have_state = true;
    in.state_valid = true;
    in.xl = 0.0;
    in.yl = 0.0;
    in.xf = -1.6;
    in.yf = 0.0;
    moving();
  }

  void moving() { in.v_leader = in.v_follower = 0.4; }
  void stopped()
  {
    in.v_leader = in.v_follower = 0.0;
    in.omega_leader = in.omega_follower = 0.0;
  }
  void clearObstacles() { in.obstacles.clear(); }
  void person(int id, double x, double y, double radius = 0.0)
  {
    in.obstacles.clear();
    add(id, x, y, radius);
  }
  void add(int id, double x, double y, double radius = 0.0)
  {
    ObstacleInput o;
    o.id = id;
    o.classification = kPerson;
    o.x = x;
    o.y = y;
    o.radius = radius;
    in.obstacles.push_back(o);
  }

  /// One step with fresh data (obstacle and state messages stamped now, unless the detector is
  /// `silent`; the plan too while `plan_fresh`).
  Decision step()
  {
    in.now = t;
    if (!silent)
      in.obstacles_stamp = t;
    in.state_stamp = t;
    if (plan_fresh)
      in.plan_stamp = t;
    const Mode before = fsa.mode();
    last = fsa.update(in);
    if (last.mode != before)
      fired = last.transition;  // table row of the latest mode change
    t += kDt;
    return last;
  }
  /// Steps for `seconds`; returns the last decision.
  Decision run(double seconds)
  {
    const int n = static_cast<int>(std::lround(seconds / kDt));
    for (int i = 0; i < n; ++i)
      step();
    return last;
  }

  /// Drives the automaton into `m` from Navigation through the paper's transitions.
  void enter(Mode m)
  {
    if (m == Mode::kLimitedNavigation)
    {
      person(1, kSideX, kSideY);
      step();
    }
    else if (m == Mode::kDeceleration || m == Mode::kWaiting)
    {
      person(1, kFrontX, kFrontY);
      step();
      if (m == Mode::kWaiting)
      {
        stopped();
        step();
      }
    }
    ASSERT_EQ(fsa.mode(), m);
  }

  BehaviorSelector fsa;
  SelectorInput in;
  Decision last;
  int fired{ 0 };
  double t{ 100.0 };
  bool silent{ false };      ///< the obstacle detector publishes nothing
  bool plan_fresh{ false };  ///< restamp the NMPC plan every step
};
}  // namespace

#endif  // TROLLEY_FSA_TEST_SELECTOR_HARNESS_H
