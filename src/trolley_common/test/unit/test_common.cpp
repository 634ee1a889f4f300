#include <gtest/gtest.h>

#include "trolley_common/assembly.h"
#include "trolley_common/grid.h"

TEST(Assembly, StackLengthMatchesPaper)
{
  trolley::AssemblyParams p;
  p.trolley_count = 5;
  EXPECT_NEAR(p.stackLength(), 1.98, 0.005);
  p.trolley_count = 8;
  EXPECT_NEAR(p.stackLength(), 2.56, 0.005);
  p.trolley_count = 3;
  EXPECT_NEAR(p.stackLength(), 1.593, 0.001);
}

TEST(Assembly, ValidateNamesBadParameter)
{
  trolley::AssemblyParams p;
  p.trolley_count = 0;
  try
  {
    p.validate();
    FAIL() << "expected an exception";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("trolley_count"), std::string::npos);
  }
  p = trolley::AssemblyParams();
  p.wheel_radius = -1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = trolley::AssemblyParams();
  EXPECT_NO_THROW(p.validate());
}

// Issue 18: one wrapping, to [-pi, pi) as OMPL's SO2 bounds require (was (-pi, pi]): 3 pi and -pi now
// wrap to -pi (the full test of the convention is test_param_table's WrapAngle.HalfOpenAtPiAsOmplSo2).
TEST(Angles, WrapIntoHalfOpenInterval)
{
  EXPECT_NEAR(trolley::wrapAngle(3.0 * M_PI), -M_PI, 1e-12);
  EXPECT_NEAR(trolley::wrapAngle(-M_PI), -M_PI, 1e-12);
  EXPECT_NEAR(trolley::wrapAngle(0.5), 0.5, 1e-12);
  EXPECT_NEAR(trolley::wrapAngle(-7.0), -7.0 + 2.0 * M_PI, 1e-12);
}

TEST(Grid, WorldCellRoundTrip)
{
  trolley::Grid g;
  g.width = 10;
  g.height = 5;
  g.resolution = 0.5;
  g.origin_x = -1.0;
  g.origin_y = 2.0;
  g.data.assign(50, 0);
  int cx, cy;
  ASSERT_TRUE(g.worldToCell(0.1, 2.6, cx, cy));
  EXPECT_EQ(cx, 2);
  EXPECT_EQ(cy, 1);
  double x, y;
  g.cellToWorld(cx, cy, x, y);
  EXPECT_NEAR(x, 0.25, 1e-12);
  EXPECT_NEAR(y, 2.75, 1e-12);
  EXPECT_FALSE(g.worldToCell(-1.1, 2.0, cx, cy));
  EXPECT_TRUE(g.occupied(-1, 0));
}
