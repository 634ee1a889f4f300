/// @file test_path_front.cpp
/// The front against the planned route (path_front.h): the geometry core, and the automaton yielding
/// only to what is in the way of the route, not to everything in the paper's 120 deg sector.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "selector_harness.h"
#include "trolley_fsa/path_front.h"

namespace
{
using trolley_fsa::PathPoint;
using trolley_fsa::RouteProgress;

std::shared_ptr<const std::vector<PathPoint>> route(std::vector<PathPoint> points)
{
  return std::make_shared<const std::vector<PathPoint>>(std::move(points));
}

/// The harness's assembly (leader at the origin, follower at -1.6 m, midpoint -0.8 m) on a straight
/// route along +x.
std::shared_ptr<const std::vector<PathPoint>> straightRoute()
{
  return route({ { -3.0, 0.0 }, { 0.0, 0.0 }, { 10.0, 0.0 } });
}
}  // namespace

TEST(PathFront, PolylineDistanceAndPrediction)
{
  const std::vector<PathPoint> line{ { 0.0, 0.0 }, { 4.0, 0.0 }, { 4.0, 4.0 } };
  EXPECT_NEAR(trolley_fsa::distanceToPolyline(line, 2.0, 1.5), 1.5, 1e-12);
  EXPECT_NEAR(trolley_fsa::distanceToPolyline(line, 5.0, 2.0), 1.0, 1e-12);
  EXPECT_NEAR(trolley_fsa::distanceToPolyline(line, -3.0, 4.0), 5.0, 1e-12);  // beyond the first end
  EXPECT_TRUE(std::isinf(trolley_fsa::distanceToPolyline({}, 0.0, 0.0)));
  // A person 2.5 m beside the line walking toward it at 1 m/s: 0.5 m left at the 2 s horizon, minus the radius.
  EXPECT_NEAR(trolley_fsa::predictedClearance(line, 2.0, -2.5, 0.25, 0.0, 1.0, 2.0), 0.25, 1e-9);
  // Walking away: the clearance is today's.
  EXPECT_NEAR(trolley_fsa::predictedClearance(line, 2.0, -2.5, 0.25, 0.0, -1.0, 2.0), 2.25, 1e-9);
  // A non-finite velocity counts as standing; a 30 m/s spike is capped at 3 m/s (reaches the line at 0.83 s).
  EXPECT_NEAR(trolley_fsa::predictedClearance(line, 2.0, -2.5, 0.0, NAN, 1.0, 2.0), 2.5, 1e-9);
  EXPECT_LT(trolley_fsa::predictedClearance(line, 2.0, -2.5, 0.0, 0.0, 30.0, 2.0), 0.05);
}

TEST(PathFront, ProgressFollowsTheRouteThroughACusp)
{
  // Out 4 m along +x, then back 4 m 0.2 m to the side (a cusp manoeuvre): the return leg passes the
  // outbound leg's places again; the projection must follow the progress, not jump to the other leg.
  const std::vector<PathPoint> r{ { 0.0, 0.0 }, { 4.0, 0.0 }, { 4.0, 0.2 }, { 0.0, 0.2 } };
  const std::vector<double> s = trolley_fsa::cumulativeLength(r);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_NEAR(s.back(), 8.2, 1e-12);
  RouteProgress p = trolley_fsa::projectOnRoute(r, s, 1.0, 0.05, RouteProgress(), 2.0);
  ASSERT_TRUE(p.valid);
  EXPECT_EQ(p.segment, 0u);
  // Moving out along the first leg, then back along the second, a few centimetres per step.
  for (double x = 1.0; x <= 3.9; x += 0.05)
    p = trolley_fsa::projectOnRoute(r, s, x, 0.1, p, 2.0);
  EXPECT_EQ(p.segment, 0u);
  for (double y = 0.1; y <= 0.2; y += 0.05)
    p = trolley_fsa::projectOnRoute(r, s, 4.0, y, p, 2.0);
  for (double x = 4.0; x >= 2.0; x -= 0.05)
    p = trolley_fsa::projectOnRoute(r, s, x, 0.1, p, 2.0);  // equidistant from both legs
  EXPECT_EQ(p.segment, 2u);
  EXPECT_NEAR(p.station, 6.2, 0.06);
  // The section ahead from there runs on along the return leg only and stops at the route's end.
  const std::vector<PathPoint> ahead = trolley_fsa::routeAhead(r, s, p, 5.0);
  ASSERT_GE(ahead.size(), 2u);
  EXPECT_NEAR(ahead.back().x, 0.0, 1e-9);
  EXPECT_NEAR(ahead.back().y, 0.2, 1e-9);
  // Cut at the requested length.
  const std::vector<PathPoint> short_ahead = trolley_fsa::routeAhead(r, s, p, 1.0);
  EXPECT_NEAR(short_ahead.back().x, 1.0, 0.06);
}

TEST(PathFront, PersonInTheSectorButBesideTheRouteIsPassedInLimitedNavigation)
{
  // 2.5 m ahead and 2.2 m to the left: inside the paper's O1 (delta = pi - 41 deg), far off the route.
  Harness paper;
  SelectorParams p;
  p.path_front = false;
  paper.fsa.setParams(p);
  paper.in.route = straightRoute();
  paper.person(1, 2.5, 2.2, 0.25);
  EXPECT_EQ(paper.step().mode, Mode::kDeceleration);

  Harness h;
  h.in.route = straightRoute();
  h.person(1, 2.5, 2.2, 0.25);
  const Decision d = h.step();
  EXPECT_EQ(d.mode, Mode::kLimitedNavigation) << d.reason;
  EXPECT_FALSE(d.hold);
  EXPECT_NE(d.reason.find("beside the route"), std::string::npos) << d.reason;
}

TEST(PathFront, PersonOnTheRouteOrWalkingIntoItStops)
{
  Harness on;
  on.in.route = straightRoute();
  on.person(1, 3.0, 0.6, 0.25);  // edge 0.35 m from the route's centre line: in the corridor
  EXPECT_EQ(on.step().mode, Mode::kDeceleration);

  // Walking into the route within the 2 s horizon (gap acceptance off: it is in front).
  SelectorParams no_gap;
  no_gap.gap_margin = 0.0;
  Harness crossing(no_gap);
  crossing.in.route = straightRoute();
  crossing.person(1, 3.0, 2.6, 0.25);
  crossing.in.obstacles[0].vy = -1.2;
  EXPECT_EQ(crossing.step().mode, Mode::kDeceleration) << crossing.last.reason;

  Harness leaving;
  leaving.in.route = straightRoute();
  leaving.person(1, 3.0, 2.6, 0.25);
  leaving.in.obstacles[0].vy = 1.2;  // walking away from it
  EXPECT_EQ(leaving.step().mode, Mode::kLimitedNavigation) << leaving.last.reason;
}

TEST(PathFront, TheRouteNotTheRayDecidesInABend)
{
  // The route bends left 1 m ahead of the leader: a person standing on it, 3 m ahead and 2 m to the left,
  // is in the way (the ray straight ahead would miss it); one on the ray straight ahead, where the route
  // no longer goes, is not.
  auto bend = route({ { -3.0, 0.0 }, { 1.0, 0.0 }, { 2.0, 0.5 }, { 3.0, 2.0 }, { 3.2, 6.0 } });
  Harness on_bend;
  on_bend.in.route = bend;
  on_bend.person(1, 3.0, 2.0, 0.25);
  EXPECT_EQ(on_bend.step().mode, Mode::kDeceleration) << on_bend.last.reason;

  Harness on_ray;
  on_ray.in.route = bend;
  on_ray.person(1, 3.8, -0.9, 0.25);
  EXPECT_EQ(on_ray.step().mode, Mode::kLimitedNavigation) << on_ray.last.reason;
}

TEST(PathFront, WithoutAUsableRouteTheSectorDecides)
{
  // No route, a route too short, a route far from the assembly (a new goal's route not yet received):
  // the person beside the route stops the assembly as in the paper.
  const std::vector<std::shared_ptr<const std::vector<PathPoint>>> routes{
    nullptr, route({ { 0.0, 0.0 } }), route({ { -3.0, 5.0 }, { 10.0, 5.0 } }),
    route({ { -3.0, 0.0 }, { NAN, 0.0 }, { 10.0, 0.0 } })
  };
  for (const auto& r : routes)
  {
    Harness h;
    h.in.route = r;
    h.person(1, 2.5, 2.2, 0.25);
    EXPECT_EQ(h.step().mode, Mode::kDeceleration) << (r ? r->size() : 0u);
  }
}

TEST(PathFront, AWaitingAssemblyResumesWhenThePersonStepsOffTheRoute)
{
  SelectorParams p;
  p.inch_after = 0.0;  // waits for the person on the route (no inching toward them)
  Harness h(p);
  h.in.route = straightRoute();
  h.enter(Mode::kWaiting);  // person 1 on the route 2 m ahead
  h.person(1, 2.0, 0.0, 0.25);
  EXPECT_EQ(h.run(3.0).mode, Mode::kWaiting);
  // Steps 0.9 m aside: edge 0.65 m from the centre line, inside corridor + hysteresis. Still waiting.
  h.person(1, 2.0, 0.9, 0.25);
  EXPECT_EQ(h.run(3.0).mode, Mode::kWaiting) << h.last.reason;
  // 2 m aside: off the route; after clear_time of nothing in front, on in Limited Navigation.
  h.person(1, 2.0, 2.0, 0.25);
  const Decision d = h.run(3.0);
  EXPECT_EQ(d.mode, Mode::kLimitedNavigation) << d.reason;
}

TEST(PathFront, ReversingAlongTheRouteLooksBehindTheFollower)
{
  // The assembly reverses (route runs toward -x from the midpoint). A person 2.5 m behind the follower and
  // 2.2 m to the side is off the route; one right behind it on the route stops it.
  auto back = route({ { 2.0, 0.0 }, { -0.8, 0.0 }, { -10.0, 0.0 } });
  for (double y : { 2.2, 0.3 })
  {
    Harness h;
    h.in.route = back;
    h.in.v_leader = h.in.v_follower = -0.3;
    h.person(1, -1.6 - 2.5, y, 0.25);
    const Decision d = h.step();
    EXPECT_EQ(d.mode, y > 1.0 ? Mode::kLimitedNavigation : Mode::kDeceleration) << y << ": " << d.reason;
  }
}

TEST(PathFront, GapAcceptanceLetsACrosserPassWhoIsGoneBeforeTheAssemblyGetsThere)
{
  // The core: in the band from 1.04 s to 3.29 s (|y| <= 1.35 m at 1.2 m/s from 2.6 m), gone for good after.
  const std::vector<PathPoint> line{ { -3.0, 0.0 }, { 10.0, 0.0 } };
  EXPECT_NEAR(trolley_fsa::corridorExit(line, 3.0, 2.6, 0.25, 0.0, -1.2, 1.1, 10.0), 3.3, 1e-9);
  EXPECT_TRUE(std::isinf(trolley_fsa::corridorExit(line, 3.0, 2.6, 0.25, 0.0, -1.2, 1.1, 2.0)));  // still in at 2 s
  EXPECT_TRUE(std::isinf(trolley_fsa::corridorExit(line, 3.0, 0.3, 0.25, 0.0, 0.0, 1.1, 10.0)));  // standing on it
  EXPECT_EQ(trolley_fsa::corridorExit(line, 3.0, 5.0, 0.25, 0.0, 1.0, 1.1, 10.0), 0.0);           // never in it
  // Walking along it toward the assembly leaves the band only beyond the route's start (through the
  // assembly, 7.4 s): the selector's arrival time (closing speed 1.4 m/s, 1.75 s) comes first.
  EXPECT_NEAR(trolley_fsa::corridorExit(line, 3.0, 0.3, 0.25, -1.0, 0.0, 1.1, 10.0), 7.4, 1e-9);
  EXPECT_NEAR(trolley_fsa::velocityAlong(line, 3.0, 0.3, -1.0, 0.5), -1.0, 1e-12);

  // The selector (moving at 0.4 m/s): the crosser 3 m ahead has left the corridor at 3.3 s, the assembly gets
  // there after 6.8 s: on in Limited Navigation. Standing on the route, walking along it toward the assembly,
  // or crossing 1 m ahead (gone at 1.6 s, the assembly there at 1.2 s): in front.
  struct Case
  {
    double x, y, vx, vy;
    Mode mode;
  };
  for (const Case& c :
       { Case{ 3.0, 2.6, 0.0, -1.2, Mode::kLimitedNavigation }, Case{ 3.0, 0.3, 0.0, 0.0, Mode::kDeceleration },
         Case{ 3.0, 0.3, -1.0, 0.0, Mode::kDeceleration }, Case{ 1.0, 1.0, 0.0, -1.2, Mode::kDeceleration } })
  {
    Harness h;
    h.in.route = straightRoute();
    h.person(1, c.x, c.y, 0.25);
    h.in.obstacles[0].vx = c.vx;
    h.in.obstacles[0].vy = c.vy;
    EXPECT_EQ(h.step().mode, c.mode) << c.x << " " << c.y << " " << c.vx << " " << c.vy << ": " << h.last.reason;
  }
  // Standing in Waiting for someone on the route: the next crosser 3 m ahead no longer holds it.
  Harness w;
  w.in.route = straightRoute();
  w.enter(Mode::kWaiting);
  w.person(2, 3.0, 2.6, 0.25);
  w.in.obstacles[0].vy = -1.2;
  EXPECT_EQ(w.run(3.5).mode, Mode::kLimitedNavigation) << w.last.reason;
}
