// Unit tests of passing people (issue 19): the room look-up of passing.h, and the automaton's Passing
// mode in an open hall, in the narrow_space map's corridor (maps/narrow_space.pgm, yield as before),
// with head-on and crossing people, with pass_people false (exactly the old automaton) and the
// hysteresis of the pass decision. The harness (selector_harness.h) has the assembly along +x,
// leader at the origin, moving at 0.4 m/s.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "selector_harness.h"
#include "trolley_fsa/passing.h"

using trolley_fsa::assessPass;
using trolley_fsa::freeDistance;
using trolley_fsa::PassAssessment;
using trolley_fsa::PassLimits;
using trolley_fsa::PathPoint;

namespace
{
constexpr double kRadius = 0.25;  // a person [m]

/// The selector's parameters with passing on (pass_people is off by default: config/fsa.yaml).
SelectorParams passing()
{
  SelectorParams p;
  p.pass_people = true;
  return p;
}

/// A free rectangle [x0, x1] x [y0, y1] at `res`, walled by one row of occupied cells all round, with
/// walls (occupied) where |y| >= half_width when half_width > 0: a corridor along x.
std::shared_ptr<trolley::Grid> hall(double half_width = 0.0, double res = 0.02)
{
  auto g = std::make_shared<trolley::Grid>();
  g->resolution = res;
  g->origin_x = -6.0;
  g->origin_y = -5.0;
  g->width = static_cast<int>(std::lround(20.0 / res));
  g->height = static_cast<int>(std::lround(10.0 / res));
  g->data.assign(static_cast<std::size_t>(g->width) * g->height, 0);
  for (int cy = 0; cy < g->height; ++cy)
    for (int cx = 0; cx < g->width; ++cx)
    {
      double x = 0.0, y = 0.0;
      g->cellToWorld(cx, cy, x, y);
      const bool border = cx == 0 || cy == 0 || cx == g->width - 1 || cy == g->height - 1;
      if (border || (half_width > 0.0 && std::fabs(y) >= half_width))
        g->data[static_cast<std::size_t>(cy) * g->width + cx] = 100;
    }
  return g;
}

/// maps/<name>.pgm as map_server reads it (trinary, negate 0, thresholds 0.65 / 0.196, origin 0).
std::shared_ptr<trolley::Grid> loadPgm(const std::string& name, double res)
{
  std::ifstream f(std::string(TROLLEY_MAPS_DIR) + "/" + name + ".pgm", std::ios::binary);
  if (!f)
    return nullptr;
  auto token = [&f]() {
    std::string t;
    while (f >> t && t[0] == '#')
      std::getline(f, t);
    return t;
  };
  if (token() != "P5")
    return nullptr;
  auto g = std::make_shared<trolley::Grid>();
  g->width = std::stoi(token());
  g->height = std::stoi(token());
  const int maxval = std::stoi(token());
  f.get();  // the single whitespace before the raster
  std::string raster(static_cast<std::size_t>(g->width) * g->height, '\0');
  f.read(&raster[0], static_cast<std::streamsize>(raster.size()));
  g->resolution = res;
  g->data.resize(raster.size());
  for (int row = 0; row < g->height; ++row)  // image row 0 is the top of the map
    for (int cx = 0; cx < g->width; ++cx)
    {
      const double v = static_cast<unsigned char>(raster[static_cast<std::size_t>(row) * g->width + cx]);
      const double occ = (maxval - v) / maxval;
      const int8_t cell = occ > 0.65 ? 100 : (occ < 0.196 ? 0 : -1);
      g->data[static_cast<std::size_t>(g->height - 1 - row) * g->width + cx] = cell;
    }
  return g;
}

/// The harness with a map.
struct PassHarness : Harness
{
  explicit PassHarness(std::shared_ptr<const trolley::Grid> map, const SelectorParams& p = passing()) : Harness(p)
  {
    in.map = std::move(map);
  }
  /// One person (id, position, velocity) replacing all others.
  void walker(int id, double x, double y, double vx = 0.0, double vy = 0.0)
  {
    person(id, x, y, kRadius);
    in.obstacles.back().vx = vx;
    in.obstacles.back().vy = vy;
  }
};

SelectorParams noPassing()
{
  SelectorParams p;
  p.pass_people = false;
  return p;
}
}  // namespace

// ---- the room look-up ------------------------------------------------------------------------

TEST(FreeDistance, StopsAtTheFirstBlockedCell)
{
  const auto g = hall(1.0);
  EXPECT_NEAR(freeDistance(*g, 0.0, 0.0, 0.0, 1.0, 5.0), 1.0, 0.02);
  EXPECT_NEAR(freeDistance(*g, 0.0, 0.3, 0.0, -1.0, 5.0), 1.3, 0.02);
  EXPECT_DOUBLE_EQ(freeDistance(*g, 0.0, 0.0, 1.0, 0.0, 2.5), 2.5);               // nothing within the limit
  EXPECT_NEAR(freeDistance(*g, 0.0, 0.0, 1.0, 0.0, 50.0), 14.0, 0.03);            // the hall's east border
  EXPECT_DOUBLE_EQ(freeDistance(trolley::Grid(), 0.0, 0.0, 1.0, 0.0, 5.0), 0.0);  // no map: no room
}

TEST(AssessPass, RoomSideAndReasons)
{
  const std::vector<PathPoint> path{ { 0.0, 0.0 }, { 10.0, 0.0 } };
  const PassLimits lim;  // social 0.8, wall margin 0.15, hysteresis 0.2
  const double width = 0.56;
  // Corridor |y| < 2.06: beside a centred person 2.06 - (0.25 + 0.8 + 0.15 + 0.56) = 0.30 m spare.
  const auto g = hall(2.06);
  PassAssessment a = assessPass(*g, path, { 3.0, 0.0, kRadius, 0.0, 0.0 }, width, 2.45, 0.4, 0, lim);
  EXPECT_TRUE(a.passable) << a.why_not;
  EXPECT_NEAR(a.room, 0.30, 0.03);
  EXPECT_NEAR(a.station, 3.0, 1e-9);
  // Person 0.3 m left of the path: the assembly goes right of it, shift 0.25 + 0.8 + 0.28 - 0.3.
  a = assessPass(*g, path, { 3.0, 0.3, kRadius, 0.0, 0.0 }, width, 2.45, 0.4, 0, lim);
  EXPECT_TRUE(a.passable);
  EXPECT_EQ(a.side, -1);
  EXPECT_NEAR(a.lateral, 0.3, 1e-9);
  EXPECT_NEAR(a.shift, 1.03, 1e-9);
  // Narrower: no room, whatever the time.
  a = assessPass(*hall(1.6), path, { 3.0, 0.0, kRadius, 0.0, 0.0 }, width, 2.45, 0.0, 0, lim);
  EXPECT_FALSE(a.passable);
  EXPECT_NE(a.why_not.find("no room beside"), std::string::npos) << a.why_not;
  // No map: never.
  a = assessPass(trolley::Grid(), path, { 3.0, 0.0, kRadius, 0.0, 0.0 }, width, 2.45, 0.4, 0, lim);
  EXPECT_FALSE(a.passable);
  EXPECT_EQ(a.why_not, "no map");
  // Head-on at 1 m/s, 1.25 m gap: met in 0.9 s.
  a = assessPass(*hall(), path, { 1.8, 0.0, kRadius, -1.0, 0.0 }, width, 1.25, 0.4, 0, lim);
  EXPECT_FALSE(a.passable);
  EXPECT_NEAR(a.time_to_meet, 1.25 / 1.4, 1e-9);
  EXPECT_NE(a.why_not.find("too soon"), std::string::npos) << a.why_not;
  // Already clear of the path by the social distance: the time does not matter.
  a = assessPass(*hall(), path, { 1.8, 1.5, kRadius, -1.0, 0.0 }, width, 1.25, 0.4, 0, lim);
  EXPECT_TRUE(a.passable) << a.why_not;
  EXPECT_EQ(a.side, -1);
  EXPECT_DOUBLE_EQ(a.shift, 0.0);
  // Non-finite velocity: not passable.
  a = assessPass(*hall(), path, { 3.0, 0.0, kRadius, NAN, 0.0 }, width, 2.45, 0.4, 0, lim);
  EXPECT_FALSE(a.passable);
}

// ---- the automaton -----------------------------------------------------------------------------

TEST(Passing, PassablePersonInAnOpenHallIsPassedNotWaitedFor)
{
  PassHarness h(hall());
  h.walker(7, 3.2, 0.3);  // standing 3.2 m ahead, 0.3 m left of the path
  Decision d = h.step();
  EXPECT_EQ(d.mode, Mode::kPassing) << d.reason;
  EXPECT_EQ(static_cast<int>(Mode::kPassing), 4);  // trolley_msgs/Behavior PASSING
  EXPECT_EQ(h.fired, 17);
  EXPECT_FALSE(d.hold);
  EXPECT_DOUBLE_EQ(d.speed_scale, SelectorParams().passing_speed_scale);
  EXPECT_EQ(d.obstacle_id, 7);
  EXPECT_EQ(d.pass_side, -1);
  EXPECT_NE(d.reason.find("Passing: passing person 7 on the right at 3.0 m"), std::string::npos) << d.reason;
  // It stays Passing while the person stands there (no chatter), never Deceleration or Waiting.
  for (int i = 0; i < 30; ++i)
    ASSERT_EQ(h.step().mode, Mode::kPassing) << h.last.reason;
  // The same person on the other side of the path: the assembly goes left of it.
  PassHarness g(hall());
  g.walker(7, 3.2, -0.3);
  EXPECT_EQ(g.step().pass_side, 1);
  EXPECT_NE(g.last.reason.find("on the left"), std::string::npos) << g.last.reason;
}

TEST(Passing, ThePassedPersonBesideThenGoneEndsInNavigation)
{
  PassHarness h(hall());
  h.walker(7, 3.2, 0.3);
  h.step();
  ASSERT_EQ(h.fsa.mode(), Mode::kPassing);
  h.run(1.0);               // dwell
  h.walker(7, -0.2, -2.0);  // beside the stack now (O2): Limited Navigation
  EXPECT_EQ(h.step().mode, Mode::kLimitedNavigation) << h.last.reason;
  EXPECT_EQ(h.fired, 22);
  h.clearObstacles();
  h.run(1.2);
  EXPECT_EQ(h.last.mode, Mode::kNavigation);
}

TEST(Passing, SamePersonInTheNarrowSpaceCorridorIsYieldedToAsToday)
{
  // maps/narrow_space: the first crate stands on the south wall at x = 6.0, leaving a 1.8 m gap
  // (y 2.4 .. 4.2) north of it; the route passes it at y = 3.1. The person stands in the gap.
  const auto map = loadPgm("narrow_space", 0.05);
  ASSERT_TRUE(map) << "maps/narrow_space.pgm";
  ASSERT_EQ(map->width, 560);
  PassHarness h(map);
  Harness old(noPassing());
  for (Harness* x : { static_cast<Harness*>(&h), &old })
  {
    x->in.xl = 3.2;
    x->in.yl = 3.1;
    x->in.xf = 1.6;
    x->in.yf = 3.1;
    x->person(7, 6.0, 3.3, kRadius);
  }
  // The same decisions, step by step, as the automaton without passing: Deceleration, then Waiting.
  for (int i = 0; i < 40; ++i)
  {
    if (i == 10)
    {
      h.stopped();
      old.stopped();
    }
    const Decision a = h.step(), b = old.step();
    ASSERT_EQ(a.mode, b.mode) << i << ": " << a.reason;
    ASSERT_DOUBLE_EQ(a.speed_scale, b.speed_scale) << i;
    ASSERT_EQ(a.hold, b.hold) << i;
    ASSERT_EQ(a.transition, b.transition) << i;
  }
  EXPECT_EQ(h.last.mode, Mode::kWaiting);
  EXPECT_NE(h.last.reason.find("person 7 in front at 2.6 m (not passed: no room beside"), std::string::npos)
      << h.last.reason;
  // Between two crates (x 6.0 and 9.2, 2.5 m apart) the corridor is 4 m wide, but within the check
  // length before and after the person the crates leave no room on either side, wherever it stands.
  const std::vector<PathPoint> path{ { 4.4, 2.2 }, { 12.0, 2.2 } };
  for (double y : { 1.0, 1.6, 2.2, 2.8, 3.4 })
  {
    const PassAssessment a = assessPass(*map, path, { 7.6, y, kRadius, 0.0, 0.0 }, 0.56, 2.5, 0.0, 0, PassLimits());
    EXPECT_FALSE(a.passable) << "y " << y << ": room " << a.room;
  }
  // The hall, same relative placement: passed.
  PassHarness open(hall());
  open.walker(7, 2.8, 0.2);
  EXPECT_EQ(open.step().mode, Mode::kPassing) << open.last.reason;
}

TEST(Passing, HeadOnTooCloseDecelerates)
{
  PassHarness h(hall());
  h.walker(3, 1.8, 0.0, -1.0, 0.0);  // walking straight at the assembly, met in 0.9 s
  Decision d = h.step();
  EXPECT_EQ(d.mode, Mode::kDeceleration) << d.reason;
  EXPECT_TRUE(d.hold);
  EXPECT_NE(d.reason.find("not passed: met in 0.9 s, too soon"), std::string::npos) << d.reason;
  // Crossing the path close ahead at 1 m/s: its reach over the next 3 s leaves no room on either side.
  PassHarness c(hall());
  c.walker(4, 2.0, 1.0, 0.0, -1.0);
  EXPECT_EQ(c.step().mode, Mode::kDeceleration) << c.last.reason;
  // Passing a standing person, then it turns and walks head-on at the assembly: Deceleration at once.
  PassHarness p(hall());
  p.walker(5, 3.2, 0.3);
  ASSERT_EQ(p.step().mode, Mode::kPassing);
  p.walker(5, 2.2, 0.3, -1.2, 0.0);
  EXPECT_EQ(p.step().mode, Mode::kDeceleration) << p.last.reason;
  EXPECT_EQ(p.fired, 19);
  // Passing, and someone steps into the protective field beside the follower: Deceleration at once.
  PassHarness f(hall());
  f.walker(5, 3.2, 0.3);
  ASSERT_EQ(f.step().mode, Mode::kPassing);
  f.add(6, -1.6, 0.55, kRadius);  // 0.05 m from the follower's side, outside the ROI
  f.step();
  EXPECT_EQ(f.last.mode, Mode::kDeceleration) << f.last.reason;
  EXPECT_EQ(f.fired, 20);
  EXPECT_EQ(f.last.field, trolley_fsa::Field::kProtective);
}

TEST(Passing, PassPeopleFalseIsExactlyTheOldAutomaton)
{
  // A walk past the assembly: the map and pass_people false change nothing against no map at all.
  PassHarness off(hall(), noPassing());
  Harness none;
  for (int i = 0; i < 120; ++i)
  {
    const double x = 4.5 - 0.06 * i, y = 0.2 + 0.01 * i;
    for (Harness* x2 : { static_cast<Harness*>(&off), &none })
    {
      x2->person(9, x, y, kRadius);
      if (i == 60)
        x2->stopped();
    }
    const Decision a = off.step(), b = none.step();
    ASSERT_EQ(a.mode, b.mode) << i;
    ASSERT_EQ(a.reason, b.reason) << i;
    ASSERT_DOUBLE_EQ(a.speed_scale, b.speed_scale) << i;
    ASSERT_EQ(a.transition, b.transition) << i;
    ASSERT_NE(a.mode, Mode::kPassing);
  }
  // The open hall's passable person: yield.
  PassHarness y(hall(), noPassing());
  y.walker(7, 3.2, 0.3);
  EXPECT_EQ(y.step().mode, Mode::kDeceleration);
}

TEST(Passing, HysteresisKeepsPassingInTheBandAndDoesNotChatter)
{
  // Spare room beside a centred person: 0.30 m (|y| < 2.06), 0.10 m (1.86), -0.05 m (1.71). Starting to
  // pass needs pass_hysteresis = 0.2 m; going on needs >= 0.
  const auto wide = hall(2.06), band = hall(1.86), narrow = hall(1.71);
  PassHarness h(wide);
  h.walker(7, 3.2, 0.0);
  ASSERT_EQ(h.step().mode, Mode::kPassing) << h.last.reason;
  // The room alternates between 0.30 and 0.10 every step: Passing throughout.
  for (int i = 0; i < 30; ++i)
  {
    h.in.map = i % 2 ? wide : band;
    ASSERT_EQ(h.step().mode, Mode::kPassing) << i << ": " << h.last.reason;
  }
  // Starting in the band: not passed.
  PassHarness s(band);
  s.walker(7, 3.2, 0.0);
  EXPECT_EQ(s.step().mode, Mode::kDeceleration) << s.last.reason;
  // Below the band: passing ends at once.
  h.in.map = narrow;
  EXPECT_EQ(h.step().mode, Mode::kDeceleration);
  // Room again before the stop: back to Passing only after min_dwell (no chatter).
  h.in.map = wide;
  EXPECT_EQ(h.step().mode, Mode::kDeceleration);
  h.run(1.0);
  EXPECT_EQ(h.last.mode, Mode::kPassing);
  EXPECT_EQ(h.fired, 24);
}

TEST(Passing, WaitingResumesByPassingAStandingPerson)
{
  // Met in 2.4 s at 0.4 m/s, too soon to move 1.33 m aside: Deceleration, then Waiting.
  PassHarness h(hall());
  h.walker(8, 1.5, 0.0);
  EXPECT_EQ(h.step().mode, Mode::kDeceleration) << h.last.reason;
  h.stopped();
  h.step();
  ASSERT_EQ(h.fsa.mode(), Mode::kWaiting);
  // Stopped, the person standing: no hurry, passable. After clear_time, Passing (row 25), not held.
  EXPECT_EQ(h.run(1.5).mode, Mode::kWaiting);
  EXPECT_NE(h.last.reason.find("person 8 in front, passable on the left"), std::string::npos) << h.last.reason;
  h.run(1.0);
  EXPECT_EQ(h.last.mode, Mode::kPassing) << h.last.reason;
  EXPECT_EQ(h.fired, 25);
  EXPECT_FALSE(h.last.hold);
}

TEST(Passing, OnlyPeopleArePassedAndNotWhileReversing)
{
  // Reversing, the ROI is behind the follower (at x = -1.6): a person there is yielded to, never passed,
  // and the same person ahead of the leader is where the assembly is not going.
  PassHarness r(hall());
  r.walker(7, -1.6 - 3.2, 0.3);
  r.in.v_leader = r.in.v_follower = -0.2;
  EXPECT_EQ(r.step().mode, Mode::kDeceleration);
  EXPECT_NE(r.last.reason.find("behind (reversing) at 3.0 m (not passed: reversing)"), std::string::npos)
      << r.last.reason;
  PassHarness a(hall());
  a.walker(7, 3.2, 0.3);
  a.in.v_leader = a.in.v_follower = -0.2;
  EXPECT_EQ(a.step().mode, Mode::kNavigation) << a.last.reason;

  PassHarness h(hall());
  h.walker(7, 3.2, 0.3);
  h.in.obstacles.back().classification = 0;  // unknown object: may be anything
  EXPECT_EQ(h.step().mode, Mode::kDeceleration);
  EXPECT_EQ(h.last.reason.find("not passed"), std::string::npos) << h.last.reason;
}

TEST(Passing, SocialDistanceMustClearTheProtectiveField)
{
  SelectorParams p;
  p.social_distance = 0.45;  // <= protective 0.4 + hysteresis 0.1
  try
  {
    p.validate();
    FAIL() << "accepted";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("social_distance"), std::string::npos) << e.what();
  }
}
