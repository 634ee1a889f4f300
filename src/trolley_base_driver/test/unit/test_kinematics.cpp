#include <gtest/gtest.h>

#include <cmath>

#include "trolley_base_driver/kinematics.h"

using namespace trolley::base_driver;

TEST(Kinematics, InverseForwardRoundTrip)
{
  DiffDriveKinematics k(0.085, 0.42);
  const WheelSpeeds w = k.inverse(0.5, 0.4);
  EXPECT_NEAR(w.left, (0.5 - 0.4 * 0.21) / 0.085, 1e-12);
  EXPECT_NEAR(w.right, (0.5 + 0.4 * 0.21) / 0.085, 1e-12);
  double v = 0, om = 0;
  k.forward(w, v, om);
  EXPECT_NEAR(v, 0.5, 1e-12);
  EXPECT_NEAR(om, 0.4, 1e-12);
  const WheelSpeeds spin = k.inverse(0.0, 1.0);
  EXPECT_NEAR(spin.left, -spin.right, 1e-12);
  EXPECT_LT(spin.left, 0.0) << "left wheel at +y runs backwards when turning left";
}

TEST(SpeedLimiter, ClampsVelocityAndRates)
{
  SpeedLimiter lim(1.0, 0.5, 2.0);
  EXPECT_DOUBLE_EQ(lim.limit(5.0, 0.0, 0.1), 0.05);
  EXPECT_DOUBLE_EQ(lim.limit(5.0, 0.99, 0.1), 1.0);
  EXPECT_DOUBLE_EQ(lim.limit(0.0, 1.0, 0.1), 0.8);      // deceleration limit
  EXPECT_DOUBLE_EQ(lim.limit(-1.0, 0.1, 0.1), -0.1);    // through zero: decel first
  EXPECT_DOUBLE_EQ(lim.limit(-1.0, -0.5, 0.1), -0.55);  // speeding up backwards
  EXPECT_DOUBLE_EQ(lim.limit(1.0, 0.3, 0.0), 0.3);
}

TEST(Odometry, StraightAndArc)
{
  DiffDriveKinematics k(0.1, 0.5);
  Odometry o(k);
  o.update(10.0, 10.0, 1.0);  // 1 m straight
  EXPECT_NEAR(o.x(), 1.0, 1e-12);
  EXPECT_NEAR(o.y(), 0.0, 1e-12);
  EXPECT_NEAR(o.linear(), 1.0, 1e-12);
  // quarter circle of radius 1 m to the left: s = pi/2, dth = pi/2
  o.reset();
  const double s = M_PI / 2, dth = M_PI / 2;
  const double dr = (s + 0.5 * dth * 0.5) / 0.1, dl = (s - 0.5 * dth * 0.5) / 0.1;
  for (int i = 0; i < 10; ++i)
    o.update(dl / 10, dr / 10, 0.1);
  EXPECT_NEAR(o.x(), 1.0, 1e-9);
  EXPECT_NEAR(o.y(), 1.0, 1e-9);
  EXPECT_NEAR(o.yaw(), M_PI / 2, 1e-9);
  EXPECT_NEAR(o.distance(), s, 1e-9);
  o.update(std::nan(""), 1.0, 0.1);
  EXPECT_NEAR(o.x(), 1.0, 1e-9) << "non-finite increments are ignored";
}
