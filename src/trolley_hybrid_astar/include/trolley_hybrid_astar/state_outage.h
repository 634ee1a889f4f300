#ifndef TROLLEY_HYBRID_ASTAR_STATE_OUTAGE_H
#define TROLLEY_HYBRID_ASTAR_STATE_OUTAGE_H

/// @file state_outage.h
/// The transport's patience with a lost assembly state (no ROS; issue 21). While /trolley/state is
/// stale or not valid (on the two computers of the robots: the robots' link down, so the follower's
/// odometry and marker no longer reach the leader's EKF, or the follower computer rebooting) the
/// NMPC and the follower's cmd_vel watchdog have stopped both robots, and the transport waits for the
/// state to come back (the link's return resumes it by itself). An outage longer than the patience
/// ends the transport: the planner aborts the goal (result NO_STATE) with message(), e.g.
/// "link to the follower lost for 30.1 s (follower odom stale 30.12 s (wall 30.12 s)); robots stopped",
/// and withdraws the path, so the robots stay stopped when the link returns.

#include <string>

namespace trolley_hybrid_astar
{

class StateOutage
{
public:
  /// `patience` [s]: the longest outage tolerated; 0 = wait for ever. Negative or non-finite throws
  /// std::invalid_argument.
  explicit StateOutage(double patience = 30.0);

  /// One monitor cycle at `now` [s]: `usable` = a fresh and valid state; `status` = the state's
  /// status (why it is not valid; empty: no state at all or none for a while). Returns true on the
  /// cycle the outage outlasts the patience and on every later one until a usable state or reset().
  bool update(double now, bool usable, const std::string& status);
  /// A new goal (or the transport ended): no outage.
  void reset();

  bool out() const { return since_ >= 0.0; }
  /// Duration of the current outage at `now` [s] (0 when none).
  double duration(double now) const { return out() ? now - since_ : 0.0; }
  double patience() const { return patience_; }
  /// The abort message once update() returned true (names the follower's link when the state's status
  /// blames a follower stream, else the state).
  std::string message(double now) const;

private:
  double patience_;
  double since_{ -1.0 };  ///< start of the current outage [s], -1 if none
  std::string status_;    ///< the state's last status during the outage
};

}  // namespace trolley_hybrid_astar

#endif  // TROLLEY_HYBRID_ASTAR_STATE_OUTAGE_H
