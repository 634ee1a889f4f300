// Drive lock-step (drive_lockstep.h): sim time waits for a live driver that falls behind, never for
// one that has not started or has been given up on, and re-engages a driver that catches up.
#include <gtest/gtest.h>

#include "trolley_sim/drive_lockstep.h"

using trolley_sim::DriveLockstep;

TEST(DriveLockstep, NoWaitBeforeTheFirstOdometry)
{
  DriveLockstep l;
  EXPECT_FALSE(l.mustWait(0, 10.0));
  EXPECT_FALSE(l.mustWait(1, 10.0));
}

TEST(DriveLockstep, WaitsForALiveDriverThatFallsBehindByMoreThanTheLag)
{
  DriveLockstep l({ 0.06, 0.5 });
  l.heard(1, 5.00);
  EXPECT_FALSE(l.mustWait(1, 5.05));  // within the lag
  EXPECT_FALSE(l.mustWait(1, 5.06));  // exactly the lag
  EXPECT_TRUE(l.mustWait(1, 5.07));   // behind: the step waits
  EXPECT_FALSE(l.mustWait(0, 5.07));  // the other robot's driver never spoke: not waited for
  l.heard(1, 5.02);
  EXPECT_FALSE(l.mustWait(1, 5.07));
  l.heard(1, 4.00);  // an older stamp (reordered) does not move it back
  EXPECT_FALSE(l.mustWait(1, 5.07));
}

TEST(DriveLockstep, ADriverGivenUpOnIsNotWaitedForUntilItCatchesUp)
{
  DriveLockstep l({ 0.06, 0.5 });
  l.heard(0, 2.0);
  ASSERT_TRUE(l.mustWait(0, 2.1));
  l.giveUp(0);  // its process was killed: the simulation runs on, the drives' own supervision acts
  EXPECT_TRUE(l.givenUp(0));
  EXPECT_FALSE(l.mustWait(0, 2.1));
  EXPECT_FALSE(l.mustWait(0, 9.0));
  l.heard(0, 8.98);  // restarted: odometry within the lag of sim time again
  EXPECT_FALSE(l.mustWait(0, 9.0));
  EXPECT_FALSE(l.givenUp(0));
  EXPECT_TRUE(l.mustWait(0, 9.1));  // and waited for again
}
