// The transport's patience with a lost /trolley/state (state_outage.h, issue 21): an outage shorter
// than the patience is waited out, a longer one ends the transport with a message naming the link.
#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

#include "trolley_hybrid_astar/state_outage.h"

using trolley_hybrid_astar::StateOutage;

TEST(StateOutage, UsableStateIsNoOutage)
{
  StateOutage o(5.0);
  for (int k = 0; k < 100; ++k)
    EXPECT_FALSE(o.update(0.2 * k, true, ""));
  EXPECT_FALSE(o.out());
  EXPECT_DOUBLE_EQ(o.duration(20.0), 0.0);
}

TEST(StateOutage, ShortOutageIsWaitedOut)
{
  StateOutage o(5.0);
  EXPECT_FALSE(o.update(10.0, true, ""));
  for (double t = 10.2; t < 14.9; t += 0.2)  // 4.7 s without a usable state
    EXPECT_FALSE(o.update(t, false, "follower odom stale 0.21 s (wall 0.21 s)")) << t;
  EXPECT_TRUE(o.out());
  EXPECT_NEAR(o.duration(14.8), 4.6, 1e-9);
  EXPECT_FALSE(o.update(15.0, true, ""));  // the link is back
  EXPECT_FALSE(o.out());
  // a second outage counts from its own start, not the first one's
  for (double t = 15.2; t < 20.0; t += 0.2)
    EXPECT_FALSE(o.update(t, false, "follower marker stale 0.6 s")) << t;
}

TEST(StateOutage, LongOutageEndsTheTransportWithTheLinkInTheMessage)
{
  StateOutage o(3.0);
  EXPECT_FALSE(o.update(20.0, false, "follower odom stale 0.21 s (wall 0.21 s)"));
  EXPECT_FALSE(o.update(22.9, false, "follower odom stale 3.1 s (wall 3.1 s)"));
  EXPECT_FALSE(o.update(23.0, false, ""));  // exactly the patience: still waiting
  EXPECT_TRUE(o.update(23.2, false, ""));   // stale: no new status, the last one is kept
  EXPECT_TRUE(o.update(23.4, false, ""));   // and stays true until a usable state
  const std::string m = o.message(23.4);
  EXPECT_EQ(m, "link to the follower lost for 3.4 s (follower odom stale 3.1 s (wall 3.1 s)); robots stopped");
  o.reset();
  EXPECT_FALSE(o.out());
  EXPECT_FALSE(o.update(24.0, false, ""));
}

TEST(StateOutage, OtherCausesAreNamedAsTheState)
{
  StateOutage o(1.0);
  EXPECT_FALSE(o.update(0.0, false, ""));
  EXPECT_TRUE(o.update(1.5, false, ""));
  EXPECT_EQ(o.message(1.5), "/trolley/state stale or invalid for 1.5 s (no /trolley/state); robots stopped");
  StateOutage p(1.0);
  p.update(0.0, false, "leader pose stale 0.6 s");
  EXPECT_TRUE(p.update(2.0, false, "leader pose stale 2.6 s"));
  EXPECT_EQ(p.message(2.0), "/trolley/state stale or invalid for 2.0 s (leader pose stale 2.6 s); robots stopped");
}

TEST(StateOutage, ZeroPatienceWaitsForEver)
{
  StateOutage o(0.0);
  EXPECT_FALSE(o.update(0.0, false, "follower odom stale"));
  EXPECT_FALSE(o.update(1.0e6, false, "follower odom stale"));
  EXPECT_TRUE(o.out());
}

TEST(StateOutage, BadPatienceIsRefused)
{
  EXPECT_THROW(StateOutage(-1.0), std::invalid_argument);
  EXPECT_THROW(StateOutage(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_THROW(StateOutage(std::numeric_limits<double>::infinity()), std::invalid_argument);
}
