#ifndef TROLLEY_SIM_PACING_H
#define TROLLEY_SIM_PACING_H

/// @file pacing.h
/// The simulation loop's pacing decisions (no ROS, no clock reads): lock-step with the
/// controller's cycles, wall-clock pacing at a real-time factor, and the localization latency
/// queue. The nodelet reads the clocks, waits and sleeps; these classes decide.
///
/// Times: sim-relative seconds (scenario start = 0) for sim time, wall seconds (any origin) for
/// wall time.

#include <cstddef>
#include <cstdint>
#include <deque>

#include "trolley_sim/scenario.h"

namespace trolley_sim
{

/// Steps between two publications of a stream at `rate` [Hz] with step `dt` [s]; 0: off (rate <= 0).
int periodSteps(double rate, double dt);

/// Lock-step with the controller (NmpcStatus.cycle_time, period): sim time may run up to the
/// controller's next cycle (plus `latency`) and no further until that cycle is reported.
class ControllerLockstep
{
public:
  /// Result of a reported cycle.
  enum class Cycle
  {
    kIgnored,   ///< without cycle_time or with a period that is not finite and > 0
    kEngaged,   ///< the first cycle: lock-step engaged
    kAdvanced,  ///< the cleared sim time moved on (or stayed: an older cycle)
  };
  /// Whether the step past sim time t may go ahead.
  enum class Gate
  {
    kFree,   ///< not engaged: run free (at most real time)
    kClear,  ///< engaged, t is cleared
    kWait,   ///< engaged, wait for the controller's next cycle
  };

  explicit ControllerLockstep(double latency = 0.0) : latency_(latency) {}

  /// A cycle at sim-relative `cycle_time` [s] (`stamped`: cycle_time was set), next one `period` later [s].
  Cycle onCycle(bool stamped, double cycle_time, double period);
  Gate gate(double t) const;
  /// The controller stayed silent for lockstep_timeout: not engaged until its next cycle.
  void giveUp() { until_ = -1.0; }
  bool engaged() const { return until_ >= 0.0; }
  /// Sim time cleared by the controller [s]; < 0: not engaged.
  double until() const { return until_; }

private:
  double latency_;
  double until_{ -1.0 };
};

/// Wall-clock pacing at a real-time factor: sim time t is due at anchor_wall + (t - anchor_sim) / rtf.
class Pacer
{
public:
  /// What the loop does after a step.
  enum class Action
  {
    kUnpaced,     ///< rtf 0: as fast as possible
    kSleep,       ///< ahead of the wall clock: sleep `sleep` [s]
    kOnTime,      ///< behind by at most max_lag: go on at once
    kReanchored,  ///< behind by more than max_lag (a loaded machine): re-anchored, no sprint
  };
  struct Decision
  {
    Action action{ Action::kUnpaced };
    double rtf{ 0.0 };    ///< real-time factor paced at
    double sleep{ 0.0 };  ///< [s of wall time] (kSleep)
  };
  /// Rate window (about once per wall second).
  struct Window
  {
    bool closed{ false };        ///< a window of >= 1 s of wall time ended with this call
    double achieved_rtf{ 0.0 };  ///< sim time / wall time over it
    double wait_share{ 0.0 };    ///< share of it spent waiting for the controller
  };

  /// `rtf`: requested real-time factor (0 = unpaced); `max_lag` [s] of wall time before re-anchoring.
  explicit Pacer(double rtf = 1.0, double max_lag = 0.5) : rtf_(rtf), max_lag_(max_lag) {}

  /// The loop starts at wall time `wall` [s].
  void start(double wall);
  /// Pacing after the step that reached sim time t at wall time `wall`. Lock-step configured but not
  /// engaged (`lockstep` && !`engaged`): at most real time, so that starting nodes are not outrun.
  Decision pace(double wall, double t, bool lockstep, bool engaged);
  /// Wall time spent waiting for the controller or the drivers before a step [s].
  void waited(double seconds) { waited_ += seconds; }
  /// Closes the rate window when it has lasted a wall second (call once per step, before pace()).
  Window window(double wall, double t);
  double requestedRtf() const { return rtf_; }

private:
  double rtf_;
  double max_lag_;
  double pace_rtf_{ -1.0 };
  double anchor_wall_{ 0.0 };
  double anchor_sim_{ 0.0 };
  double window_wall_{ 0.0 };
  double window_sim_{ 0.0 };
  double waited_{ 0.0 };
};

/// A localization estimate waiting for its latency to pass.
struct PendingLocalization
{
  double publish_at{ 0.0 };  ///< sim-relative [s]
  double stamp{ 0.0 };       ///< measurement time, sim-relative [s]
  std::size_t robot{ 0 };
  Pose2 estimate;           ///< map -> base_link estimate [m, m, rad]
  bool have_odom{ false };  ///< `odom` holds odom -> base_link at the measurement time (direct mode)
  Pose2 odom;
};

/// FIFO of localization estimates released once their latency has passed.
class LocalizationQueue
{
public:
  enum class Pop
  {
    kDue,     ///< `out` holds the oldest estimate, due at t
    kNotYet,  ///< the oldest is due later
    kEmpty,
  };
  void push(const PendingLocalization& p) { q_.push_back(p); }
  /// The oldest estimate if due at sim-relative t [s] (1e-9 s tolerance).
  Pop pop(double t, PendingLocalization& out);
  std::size_t size() const { return q_.size(); }

private:
  std::deque<PendingLocalization> q_;
};

}  // namespace trolley_sim

#endif  // TROLLEY_SIM_PACING_H
