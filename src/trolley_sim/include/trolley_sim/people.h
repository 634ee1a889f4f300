#ifndef TROLLEY_SIM_PEOPLE_H
#define TROLLEY_SIM_PEOPLE_H

/// @file people.h
/// Social-force pedestrians (Helbing & Molnar 1995) walking cyclic routes (no ROS):
///   dv/dt = (v0 e - v) / tau + sum_j A_p exp((2R - d_ij) / B_p) n_ij
///         + A_w exp((R - d_w) / B_w) n_w + sum_b A_r exp((R - d_b) / B_r) n_b,
/// where the people and body terms are weighted by the anisotropy lambda + (1 - lambda)(1 + cos phi)/2
/// and get a tangential share `deflection` toward the walking side (the right when head-on),
/// e toward the next waypoint, d_ij the separation at the predicted closest approach within the
/// anticipation time t_ca (the term divided by 1 + t_ca), n unit vectors pointing away from other people, the nearest wall
/// and each body of the assembly (boxes). Speeds are capped at max_speed_factor * v0 and a step
/// that would put a person into a wall is cut back along the wall. People queue behind a body they
/// cannot pass (no room between it and the walls): v0 drops to the body's speed, closing to a gap.
/// Nobody walks into a body standing still (slower than 0.05 m/s): the velocity component that
/// would bring a disc closer than R to it is removed (they stop or slide along it), however hard
/// the crowd behind pushes; only a moving body can come into contact with a person.

#include <random>
#include <vector>

#include "trolley_sim/scenario.h"
#include "trolley_sim/sim_params.h"
#include "trolley_sim/world.h"

namespace trolley_sim
{

struct Person
{
  int id{ 0 };
  Vec2 position;                ///< [m]
  Vec2 velocity;                ///< [m/s]
  double desired_speed{ 1.0 };  ///< v0 [m/s]
  std::vector<Vec2> route;      ///< empty: stands (a one-way route that has been walked)
  std::size_t next{ 0 };        ///< index of the waypoint walked to
  bool loop{ true };            ///< false: the route is walked once
  double start_time{ 0.0 };     ///< one-way people enter the scene at this sim time [s]
  /// One-way people are only in the scene from start_time until they reach their last
  /// waypoint (they enter and leave through doors): while gone they are parked far outside the
  /// map, so that nothing (LiDAR, collisions, forces) sees them.
  bool gone{ false };
  Vec2 home;                ///< where they enter the scene [m]
  double stuck_for{ 0.0 };  ///< how long they have queued behind a body standing still [s]
};

class Crowd
{
public:
  explicit Crowd(const PeopleParams& p = PeopleParams()) : p_(p) {}

  const PeopleParams& params() const { return p_; }
  std::vector<Person>& people() { return people_; }
  const std::vector<Person>& people() const { return people_; }

  /// Spawns the scenario's groups: person k of a group starts start_offset + k * spacing along
  /// its (closed) route, with a speed drawn from N(speed, speed_sigma) clipped to [0.2, 2] v.
  void spawn(const std::vector<PersonGroup>& groups, std::mt19937_64& rng);

  /// Adds one person (ids assigned in order).
  /// Takes a person out of the scene (see Person::gone).
  static void park(Person& p);

  void add(const Vec2& position, const std::vector<Vec2>& route, double speed, std::size_t next = 0, bool loop = true,
           double start_time = 0.0);

  /// Advances every person by dt [s] among the walls and the given body boxes. `velocities` (empty, or
  /// one per body [m/s]) are the bodies' velocities: people evade a moving body at the predicted
  /// closest approach within anticipation_time, as they evade each other (a pedestrian overtaking
  /// the assembly does not cut in at the leader).
  void step(double dt, const World& world, const std::vector<OrientedBox>& bodies,
            const std::vector<Vec2>& velocities = {});

private:
  /// The person's desired speed [m/s] after queueing (PeopleParams::follow_lookahead): below
  /// desired_speed behind a body in their way that does not come toward them and that the walls
  /// leave no room to pass beside (checked now, half-way and when they would draw level). Marks
  /// those bodies in queued_ (their repulsion then has no sideways deflection).
  double queueSpeed(const Person& me, const Vec2& heading, const World& world, const std::vector<OrientedBox>& bodies,
                    const std::vector<Vec2>& velocities);

  /// Adds a repulsion of magnitude a [m/s^2] along n (away from the obstacle), weighted by
  /// anisotropy and with a tangential deflection toward the side of the obstacle's centre the
  /// person is on (from_centre: obstacle centre -> person).
  void addRepulsion(Vec2& f, double a, const Vec2& n, const Vec2& from_centre, const Vec2& heading,
                    double deflection) const;

  PeopleParams p_;

  double time_{ 0.0 };  ///< sim time of the crowd (sum of the steps) [s]
  std::vector<Person> people_;
  std::vector<Vec2> forces_;
  /// Turns `me` round after queue_patience: the route walked backwards from the waypoint before the
  /// one they were heading for (a one-way route then ends at their door, `home`, where they leave).
  static void turnRound(Person& me);

  std::vector<char> queued_;       ///< per body: the person being stepped queues behind it
  bool queued_at_still_{ false };  ///< the person being stepped queues behind a body standing still
};

}  // namespace trolley_sim

#endif  // TROLLEY_SIM_PEOPLE_H
