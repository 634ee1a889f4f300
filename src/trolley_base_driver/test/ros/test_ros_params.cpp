// The typed parameter conversions of the nodelets (no master needed): a wrong type, NaN or inf
// is an error naming the key, never a silent default (issue 17, "silent fallbacks").
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "../../src/nodelets/ros_params.h"

using namespace trolley::base_driver;
using XmlRpc::XmlRpcValue;

namespace
{
std::string errorOf(const std::function<void()>& f)
{
  try
  {
    f();
  }
  catch (const std::invalid_argument& e)
  {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(RosParams, NumbersAcceptIntAndDoubleOnly)
{
  EXPECT_EQ(toNumber(XmlRpcValue(0.25), "/d/cmd_timeout"), 0.25);
  EXPECT_EQ(toNumber(XmlRpcValue(2), "/d/counts_per_rev"), 2.0);
  std::string e = errorOf([] { toNumber(XmlRpcValue("abc"), "/d/wheel_radius"); });
  EXPECT_NE(e.find("'/d/wheel_radius' must be a number, got 'abc' (a string)"), std::string::npos) << e;
  e = errorOf([] { toNumber(XmlRpcValue(std::numeric_limits<double>::quiet_NaN()), "/d/cmd_timeout"); });
  EXPECT_NE(e.find("'/d/cmd_timeout' must be a finite number"), std::string::npos) << e;
  e = errorOf([] { toNumber(XmlRpcValue(std::numeric_limits<double>::infinity()), "/d/cmd_timeout"); });
  EXPECT_NE(e.find("'/d/cmd_timeout' must be a finite number"), std::string::npos) << e;
  e = errorOf([] { toNumber(XmlRpcValue(true), "/d/gear_ratio"); });
  EXPECT_NE(e.find("(a boolean)"), std::string::npos) << e;
}

TEST(RosParams, IntegersBoolsAndStringsAreStrict)
{
  EXPECT_EQ(toInteger(XmlRpcValue(3), "/d/quick_stop_option_code"), 3);
  std::string e = errorOf([] { toInteger(XmlRpcValue(1.5), "/d/left/node_id"); });
  EXPECT_NE(e.find("'/d/left/node_id' must be an integer, got 1.5 (a double)"), std::string::npos) << e;
  e = errorOf([] { toInteger(XmlRpcValue("one"), "/d/left/node_id"); });
  EXPECT_NE(e.find("'one' (a string)"), std::string::npos) << e;
  EXPECT_TRUE(toBool(XmlRpcValue(true), "/d/use_sync"));
  e = errorOf([] { toBool(XmlRpcValue("yes please"), "/d/use_sync"); });
  EXPECT_NE(e.find("'/d/use_sync' must be true or false"), std::string::npos) << e;
  EXPECT_EQ(toText(XmlRpcValue("udp"), "/d/transport"), "udp");
  e = errorOf([] { toText(XmlRpcValue(7), "/d/transport"); });
  EXPECT_NE(e.find("'/d/transport' must be a string, got 7 (an integer)"), std::string::npos) << e;
}
