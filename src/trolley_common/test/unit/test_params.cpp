// Strict parameter reading (params.h) and the assembly read from a parameter tree
// (assembly_reader.h): no master, the trees are built here as rosparam would load them.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "trolley_common/assembly_reader.h"
#include "trolley_common/params.h"

namespace
{

const char* kNs = "/trolley/assembly";

/// config/assembly.yaml as rosparam loads it (ints stay ints, floats doubles).
XmlRpc::XmlRpcValue assemblyTree()
{
  XmlRpc::XmlRpcValue t;
  t["trolley_count"] = 3;
  XmlRpc::XmlRpcValue table;
  table.setSize(12);
  for (int i = 0; i < 12; ++i)
    table[i] = 1.013 + 0.1933 * (i + 1);
  t["stack_length_table"] = table;
  t["trolley"]["width"] = 0.56;
  t["trolley"]["height"] = 1.0;
  t["trolley"]["nesting_pitch"] = 0.1933;
  t["stack_overhang"] = 0.1;
  t["robot"]["length"] = 0.6;
  t["robot"]["width"] = 0.5;
  t["robot"]["wheel_radius"] = 0.085;
  t["robot"]["wheel_separation"] = 0.42;
  t["marker"]["radius"] = 0.05;
  t["marker"]["z_min"] = 1.1;
  t["marker"]["z_max"] = 1.5;
  t["lidar"]["leader"]["x"] = 0.2;
  t["lidar"]["leader"]["z"] = 1.3;
  t["lidar"]["follower"]["x"] = 0.2;
  t["lidar"]["follower"]["z"] = 1.3;
  t["bearing_limit"] = 0.7854;
  t["safety_margin"] = 0.1;
  return t;
}

/// The message of the exception readAssembly() throws for the tree (empty if none).
std::string assemblyError(const XmlRpc::XmlRpcValue& tree)
{
  try
  {
    trolley::readAssembly(trolley::ParamReader(tree, kNs));
  }
  catch (const std::invalid_argument& e)
  {
    return e.what();
  }
  return "";
}

const double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

TEST(ParamReader, MissingKeysGiveTheFallbackOrAnError)
{
  XmlRpc::XmlRpcValue t;
  t["a"] = 1.5;
  const trolley::ParamReader r(t, "/ns");
  EXPECT_DOUBLE_EQ(r.number("a", 0.0), 1.5);
  EXPECT_DOUBLE_EQ(r.number("b", 7.0), 7.0);
  EXPECT_DOUBLE_EQ(r.number("deep/er/key", 7.0), 7.0);
  try
  {
    r.requireNumber("b");
    FAIL() << "expected a ParamError";
  }
  catch (const trolley::ParamError& e)
  {
    EXPECT_EQ(e.key(), "/ns/b");
    EXPECT_STREQ(e.what(), "/ns/b: is required but not set");
  }
  // an unset namespace reads as empty
  const trolley::ParamReader empty(XmlRpc::XmlRpcValue(), "/nothing");
  EXPECT_FALSE(empty.has("x"));
  EXPECT_EQ(empty.integer("x", 4), 4);
}

TEST(ParamReader, WrongTypesAreErrorsNamingTheKey)
{
  XmlRpc::XmlRpcValue t;
  t["s"] = std::string("abc");
  t["b"] = true;
  t["i"] = 3;
  t["d"] = 2.5;
  t["nan"] = kNaN;
  t["inf"] = std::numeric_limits<double>::infinity();
  const trolley::ParamReader r(t, "/ns/");
  auto message = [](auto&& f) {
    try
    {
      f();
    }
    catch (const trolley::ParamError& e)
    {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(message([&] { r.number("s", 0.0); }), "/ns/s: expected a number, got string 'abc'");
  EXPECT_EQ(message([&] { r.number("b", 0.0); }), "/ns/b: expected a number, got boolean true");
  EXPECT_EQ(message([&] { r.number("nan", 0.0); }), "/ns/nan: expected a finite number, got number nan");
  EXPECT_EQ(message([&] { r.number("inf", 0.0); }), "/ns/inf: expected a finite number, got number inf");
  EXPECT_EQ(message([&] { r.integer("d", 0); }), "/ns/d: expected an integer, got number 2.5");
  EXPECT_EQ(message([&] { r.boolean("i", false); }), "/ns/i: expected true or false, got integer 3");
  EXPECT_EQ(message([&] { r.string("d", ""); }), "/ns/d: expected a string, got number 2.5");
  EXPECT_EQ(message([&] { r.numbers("d", {}); }), "/ns/d: expected a list of numbers, got number 2.5");
  EXPECT_EQ(message([&] { r.number("s/x", 0.0); }), "/ns/s: expected a mapping, got string 'abc'");
  // accepted conversions: an integer where a number is expected, an integral double as an integer
  EXPECT_DOUBLE_EQ(r.number("i", 0.0), 3.0);
  XmlRpc::XmlRpcValue t2;
  t2["n"] = 4.0;
  EXPECT_EQ(trolley::ParamReader(t2, "/x").integer("n", 0), 4);
  EXPECT_TRUE(r.boolean("b", false));
  EXPECT_EQ(r.string("s", ""), "abc");
}

TEST(ParamReader, BoundsAreCheckedAndDescribed)
{
  XmlRpc::XmlRpcValue t;
  t["zero"] = 0.0;
  t["neg"] = -1;
  t["list"].setSize(2);
  t["list"][0] = 1.0;
  t["list"][1] = std::string("x");
  const trolley::ParamReader r(t, "/p");
  EXPECT_THROW(r.number("zero", 1.0, trolley::Bounds::positive()), trolley::ParamError);
  EXPECT_DOUBLE_EQ(r.number("zero", 1.0, trolley::Bounds::nonNegative()), 0.0);
  try
  {
    r.integer("neg", 0, trolley::Bounds::atLeast(1));
    FAIL();
  }
  catch (const trolley::ParamError& e)
  {
    EXPECT_STREQ(e.what(), "/p/neg: must be >= 1, got integer -1");
  }
  try
  {
    r.numbers("list", {});
    FAIL();
  }
  catch (const trolley::ParamError& e)
  {
    EXPECT_EQ(e.key(), "/p/list[1]");
  }
  EXPECT_EQ(trolley::Bounds::between(0.0, 1.0).describe(), "in [0, 1]");
  EXPECT_EQ(trolley::Bounds::positive().describe(), "> 0");
}

TEST(ParamReader, UnreadKeysAreReported)
{
  XmlRpc::XmlRpcValue t;
  t["robot"]["wheel_radius"] = 0.1;
  t["robot"]["wheel_raduis"] = 0.2;
  t["other"] = 1;
  const trolley::ParamReader r(t, "/a");
  r.number("robot/wheel_radius", 0.0);
  const auto unread = r.unreadKeys();
  ASSERT_EQ(unread.size(), 2u);
  EXPECT_EQ(unread[0], "other");
  EXPECT_EQ(unread[1], "robot/wheel_raduis");
}

TEST(AssemblyReader, TheWorkspaceAssemblyReadsAsTheDefaults)
{
  const trolley::AssemblyParams p = trolley::readAssembly(trolley::ParamReader(assemblyTree(), kNs));
  EXPECT_EQ(p.trolley_count, 3);
  EXPECT_NEAR(p.stackLength(), 1.5929, 1e-4);
  EXPECT_DOUBLE_EQ(p.wheel_radius, 0.085);
  EXPECT_DOUBLE_EQ(p.leader_lidar_z, 1.3);
  const trolley::ParamReader r(assemblyTree(), kNs);
  trolley::readAssembly(r);
  EXPECT_TRUE(r.unreadKeys().empty()) << "assembly.yaml has a key readAssembly() does not read: "
                                      << r.unreadKeys().front();
}

// The cases: each was ignored or defaulted without a word before (pnh.param keeps the
// default on a type mismatch; NaN passed every check but the positive ones).
TEST(AssemblyReader, NonNumericWheelRadiusIsAnErrorNamingTheKey)
{
  XmlRpc::XmlRpcValue t = assemblyTree();
  t["robot"]["wheel_radius"] = std::string("abc");
  EXPECT_EQ(assemblyError(t), "/trolley/assembly/robot/wheel_radius: expected a number, got string 'abc'");
  t["robot"]["wheel_radius"] = kNaN;
  EXPECT_EQ(assemblyError(t), "/trolley/assembly/robot/wheel_radius: expected a finite number, got number nan");
  t["robot"]["wheel_radius"] = std::string("NaN");  // YAML's plain NaN is a string
  EXPECT_NE(assemblyError(t).find("robot/wheel_radius: expected a number"), std::string::npos);
}

TEST(AssemblyReader, NaNLidarMountIsAnError)
{
  XmlRpc::XmlRpcValue t = assemblyTree();
  t["lidar"]["follower"]["z"] = kNaN;
  EXPECT_EQ(assemblyError(t), "/trolley/assembly/lidar/follower/z: expected a finite number, got number nan");
  t = assemblyTree();
  t["lidar"]["leader"]["x"] = kNaN;
  EXPECT_NE(assemblyError(t).find("/trolley/assembly/lidar/leader/x"), std::string::npos);
  // and the core's own validate() (used by code that fills the struct itself) agrees
  trolley::AssemblyParams p;
  p.follower_lidar_x = kNaN;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

TEST(AssemblyReader, TrolleyCountOutsideTheTable)
{
  XmlRpc::XmlRpcValue t = assemblyTree();
  t["trolley_count"] = 0;
  EXPECT_EQ(assemblyError(t), "/trolley/assembly/trolley_count: must be >= 1, got integer 0");
  t["trolley_count"] = -3;
  EXPECT_EQ(assemblyError(t), "/trolley/assembly/trolley_count: must be >= 1, got integer -3");
  t["trolley_count"] = 40;
  EXPECT_EQ(assemblyError(t), "/trolley/assembly/trolley_count: is 40 but /trolley/assembly/stack_length_table "
                              "has lengths for 1..12 trolleys");
  t["trolley_count"] = std::string("five");
  EXPECT_EQ(assemblyError(t), "/trolley/assembly/trolley_count: expected an integer, got string 'five'");
}

TEST(AssemblyReader, NaNOrNegativeStackLengthIsAnError)
{
  XmlRpc::XmlRpcValue t = assemblyTree();
  t["stack_length_table"][2] = kNaN;
  EXPECT_EQ(assemblyError(t), "/trolley/assembly/stack_length_table[2]: expected a finite number, got number nan");
  t["stack_length_table"][2] = -1.5;
  EXPECT_EQ(assemblyError(t), "/trolley/assembly/stack_length_table[2]: must be > 0, got number -1.5");
  t["stack_length_table"] = XmlRpc::XmlRpcValue();
  t["stack_length_table"].setSize(0);
  EXPECT_NE(assemblyError(t).find("stack_length_table: expected at least 1"), std::string::npos);
}

TEST(AssemblyReader, OtherRangesAndCrossChecks)
{
  XmlRpc::XmlRpcValue t = assemblyTree();
  t["robot"]["length"] = -0.6;
  EXPECT_NE(assemblyError(t).find("robot/length: must be > 0"), std::string::npos);
  t = assemblyTree();
  t["bearing_limit"] = 2.0;
  EXPECT_NE(assemblyError(t).find("bearing_limit: must be in (0, 1.5708]"), std::string::npos);
  t = assemblyTree();
  t["marker"]["z_max"] = 1.0;
  EXPECT_NE(assemblyError(t).find("marker/z_max: must exceed /trolley/assembly/marker/z_min"), std::string::npos);
  t = assemblyTree();
  t["robot"] = 3;
  EXPECT_EQ(assemblyError(t), "/trolley/assembly/robot: expected a mapping, got integer 3");
  t = assemblyTree();
  t["safety_margin"] = -0.1;
  EXPECT_NE(assemblyError(t).find("safety_margin: must be >= 0"), std::string::npos);
}
