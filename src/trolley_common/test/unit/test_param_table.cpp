/// The parameter table (param_table.h), the generic reconfigure (reconfigure_table.h), the
/// validation helpers and the angle wrapping: no ROS, no master.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "trolley_common/angles.h"
#include "trolley_common/param_table.h"
#include "trolley_common/reconfigure_table.h"
#include "trolley_common/validation.h"

namespace
{
struct Noise
{
  double yaw{ 0.01 };  ///< [rad^2/s]
};

struct Params
{
  double rate{ 50.0 };
  int count{ 3 };
  bool enabled{ true };
  std::string frame{ "map" };
  std::string mode{ "monotone" };
  double steer{ 0.5 * M_PI / 180.0 * 70.0 };  ///< [rad], YAML in degrees
  std::vector<double> table{ 1.0, 2.0 };
  Noise noise;
};

const trolley::ParamTable<Params>& table()
{
  using P = Params;
  using trolley::Bounds;
  static const auto t = trolley::ParamTable<P>()
                            .add("rate", &P::rate, "Hz", "output rate", Bounds::positive())
                            .add("count", &P::count, "-", "how many", Bounds::between(1, 10))
                            .add("enabled", &P::enabled, "on or off")
                            .add("frame", &P::frame, "frame of the output", trolley::nonEmpty())
                            .add("mode", &P::mode, "barrier strategy", trolley::oneOf({ "monotone", "adaptive" }))
                            .addScaled("steer_deg", &P::steer, M_PI / 180.0, "deg", "steer limit",
                                       Bounds::between(0, 90))
                            .add("table", &P::table, "m", "lengths", Bounds::positive(), 1)
                            .add("noise/yaw", &P::noise, &Noise::yaw, "rad^2/s", "yaw random walk",
                                 Bounds::nonNegative());
  return t;
}

std::string errorOf(const std::function<void()>& f)
{
  try
  {
    f();
  }
  catch (const trolley::ParamError& e)
  {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ParamTable, SetsEveryTypeAndKeepsDefaultsOfUnsetKeys)
{
  Params p;
  table().set(p, "rate", 30.0);
  table().set(p, "count", 5);
  table().set(p, "enabled", false);
  table().set(p, "frame", std::string("odom"));
  table().set(p, "noise/yaw", 0.5);
  table().set(p, "table", std::vector<double>{ 3.0 });
  EXPECT_DOUBLE_EQ(p.rate, 30.0);
  EXPECT_EQ(p.count, 5);
  EXPECT_FALSE(p.enabled);
  EXPECT_EQ(p.frame, "odom");
  EXPECT_DOUBLE_EQ(p.noise.yaw, 0.5);
  EXPECT_EQ(p.table, std::vector<double>{ 3.0 });
  EXPECT_EQ(p.mode, "monotone");  // not set: default kept
}

TEST(ParamTable, DoubleTakesAnIntegerButIntegerTakesNoDouble)
{
  Params p;
  table().set(p, "rate", 20);
  EXPECT_DOUBLE_EQ(p.rate, 20.0);
  EXPECT_EQ(errorOf([&] { table().set(p, "count", 2.0); }), "count: must be an integer, got 2 (a double)");
  EXPECT_EQ(p.count, 3);
}

TEST(ParamTable, WrongTypeOrNanThrowsNamingTheKey)
{
  Params p;
  EXPECT_EQ(errorOf([&] { table().set(p, "rate", std::string("abc"), "/ekf/rate"); }),
            "/ekf/rate: must be a number, got 'abc' (a string)");
  EXPECT_EQ(errorOf([&] { table().set(p, "rate", std::nan("")); }),
            "rate: must be a finite number, got nan (a double)");
  EXPECT_EQ(errorOf([&] { table().set(p, "enabled", 1); }), "enabled: must be true or false, got 1 (an integer)");
  EXPECT_EQ(errorOf([&] { table().set(p, "frame", 3.0); }), "frame: must be a string, got 3 (a double)");
  EXPECT_EQ(errorOf([&] { table().set(p, "table", 3.0); }), "table: must be a list of numbers, got 3 (a double)");
  EXPECT_EQ(errorOf([&] { table().set(p, "nope", 3.0); }), "nope: is not a parameter of this component");
  EXPECT_TRUE((std::is_base_of<std::invalid_argument, trolley::ParamError>::value));
  EXPECT_DOUBLE_EQ(p.rate, 50.0);  // unchanged by every refused value
}

TEST(ParamTable, BoundsViolationNamesKeyValueAndBounds)
{
  Params p;
  EXPECT_EQ(errorOf([&] { table().set(p, "rate", 0); }), "rate: must be > 0, got 0 (an integer)");
  EXPECT_EQ(errorOf([&] { table().set(p, "count", 11); }), "count: must be in [1, 10], got 11 (an integer)");
  EXPECT_EQ(errorOf([&] { table().set(p, "noise/yaw", -0.5); }), "noise/yaw: must be >= 0, got -0.5 (a double)");
  EXPECT_EQ(errorOf([&] {
              table().set(p, "table", std::vector<double>{ 1.0, -2.0 });
            }),
            "table: must be > 0, got -2 at [1]");
  EXPECT_EQ(errorOf([&] { table().set(p, "table", std::vector<double>{}); }),
            "table: must have at least 1 numbers, got 0");
}

TEST(ParamTable, ValidatorsAndScale)
{
  Params p;
  EXPECT_EQ(errorOf([&] { table().set(p, "frame", std::string()); }), "frame: must not be empty");
  EXPECT_EQ(errorOf([&] { table().set(p, "mode", std::string("fast")); }),
            "mode: must be one of 'monotone', 'adaptive', got 'fast'");
  table().set(p, "steer_deg", 45);
  EXPECT_DOUBLE_EQ(p.steer, M_PI / 4.0);
  EXPECT_DOUBLE_EQ(std::get<double>(table().get(p, "steer_deg")), 45.0);
  EXPECT_NE(errorOf([&] { table().set(p, "steer_deg", 100.0); }).find("in [0, 90]"), std::string::npos);
}

TEST(ParamTable, CheckNamesTheFirstBadMember)
{
  Params p;
  EXPECT_NO_THROW(table().check(p));
  p.count = 0;
  EXPECT_EQ(errorOf([&] { table().check(p, "ekf parameter "); }),
            "ekf parameter 'count': must be in [1, 10], got 0 (an integer)");
}

TEST(ParamTable, IncludePrefixesAnotherTable)
{
  struct Node
  {
    Params inner;
    double timeout{ 1.0 };
  };
  const auto t = trolley::ParamTable<Node>()
                     .add("timeout", &Node::timeout, "s", "timeout", trolley::Bounds::positive())
                     .include("inner/", &Node::inner, table());
  Node n;
  t.set(n, "inner/rate", 5.0);
  t.set(n, "inner/noise/yaw", 0.25);
  EXPECT_DOUBLE_EQ(n.inner.rate, 5.0);
  EXPECT_DOUBLE_EQ(n.inner.noise.yaw, 0.25);
  EXPECT_EQ(t.entries().size(), table().entries().size() + 1);
  EXPECT_THROW(trolley::ParamTable<Node>().add("a", &Node::timeout, "s", "x").add("a", &Node::timeout, "s", "y"),
               std::logic_error);
}

TEST(ParamTable, YamlTemplateIsDocumentedAndReadsBackToTheDefaults)
{
  const std::string y = table().yamlTemplate();
  EXPECT_NE(y.find("# output rate [Hz] (> 0)\nrate: 50.0\n"), std::string::npos) << y;
  EXPECT_NE(y.find("# how many [-] (1..10)\ncount: 3\n"), std::string::npos) << y;
  EXPECT_NE(y.find("# on or off\nenabled: true\n"), std::string::npos) << y;
  EXPECT_NE(y.find("# steer limit [deg] (0..90)\nsteer_deg: 35.0\n"), std::string::npos) << y;
  EXPECT_NE(y.find("noise:\n  # yaw random walk [rad^2/s] (>= 0)\n  yaw: 0.01\n"), std::string::npos) << y;
  // Every value reads back (yaml-cpp) to the struct default, through the table's own check.
  const YAML::Node root = YAML::Load(y);
  Params p;
  p.rate = p.noise.yaw = 0.0;
  p.count = 0;
  p.frame.clear();
  table().set(p, "rate", root["rate"].as<double>());
  table().set(p, "count", root["count"].as<int>());
  table().set(p, "frame", root["frame"].as<std::string>());
  table().set(p, "noise/yaw", root["noise"]["yaw"].as<double>());
  table().set(p, "steer_deg", root["steer_deg"].as<double>());
  const Params d;
  EXPECT_EQ(p.rate, d.rate);
  EXPECT_EQ(p.count, d.count);
  EXPECT_EQ(p.frame, d.frame);
  EXPECT_EQ(p.noise.yaw, d.noise.yaw);
  EXPECT_NEAR(p.steer, d.steer, 1e-15);
  EXPECT_EQ(root["table"].size(), 2u);
}

TEST(ParamTable, YamlValuesAreTypedForYaml11Readers)
{
  EXPECT_EQ(trolley::yamlValue(1e-4), "0.0001");
  EXPECT_EQ(trolley::yamlValue(1e-9), "1.0e-09");
  EXPECT_EQ(trolley::yamlValue(20.0), "20.0");
  EXPECT_EQ(trolley::yamlValue(std::string("yes")), "'yes'");
  EXPECT_EQ(trolley::yamlValue(std::string("/leader_base_driver")), "/leader_base_driver");
  EXPECT_EQ(trolley::yamlValue(std::string("")), "''");
  EXPECT_EQ(trolley::yamlValue(std::numeric_limits<double>::infinity()), ".inf");
}

// ---- applyReconfigure with a Config shaped like dynamic_reconfigure's generated one ----------------

struct FakeConfig
{
  double rate{ 50.0 };
  int count{ 3 };
  bool enabled{ true };
  std::string frame{ "map" };
  double unrelated{ 7.0 };  ///< a key of another table

  class AbstractParamDescription
  {
  public:
    AbstractParamDescription(std::string n, std::string t) : name(std::move(n)), type(std::move(t)) {}
    virtual ~AbstractParamDescription() = default;
    std::string name, type;
  };
  template <class T>
  class ParamDescription final : public AbstractParamDescription
  {
  public:
    ParamDescription(std::string n, std::string t, T FakeConfig::*f) : AbstractParamDescription(n, t), field(f) {}
    T FakeConfig::*field;
  };
  using Ptr = std::shared_ptr<const AbstractParamDescription>;
  static const std::vector<Ptr>& __getParamDescriptions__()
  {
    static const std::vector<Ptr> d = {
      std::make_shared<ParamDescription<double>>("rate", "double", &FakeConfig::rate),
      std::make_shared<ParamDescription<int>>("count", "int", &FakeConfig::count),
      std::make_shared<ParamDescription<bool>>("enabled", "bool", &FakeConfig::enabled),
      std::make_shared<ParamDescription<std::string>>("frame", "str", &FakeConfig::frame),
      std::make_shared<ParamDescription<double>>("unrelated", "double", &FakeConfig::unrelated),
    };
    return d;
  }
  static const FakeConfig& __getDefault__()
  {
    static const FakeConfig c;
    return c;
  }
};

TEST(Reconfigure, AppliesChangedKeysAndLeavesOthers)
{
  Params p;
  FakeConfig c;
  c.rate = 20.0;
  c.enabled = false;
  c.unrelated = -1.0;
  const auto r = trolley::applyReconfigure(table(), c, p);
  EXPECT_EQ(r.applied, (std::vector<std::string>{ "rate", "enabled" }));
  EXPECT_TRUE(r.rejected.empty());
  EXPECT_DOUBLE_EQ(p.rate, 20.0);
  EXPECT_FALSE(p.enabled);
}

TEST(Reconfigure, RefusedKeyKeepsItsOldValueAndIsReportedBack)
{
  Params p;
  FakeConfig c;
  c.rate = -5.0;  // out of bounds
  c.count = 4;    // fine
  const auto r = trolley::applyReconfigure(table(), c, p);
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_EQ(r.rejected[0].key, "rate");
  EXPECT_EQ(r.rejected[0].reason, "must be > 0, got -5 (a double)");
  EXPECT_DOUBLE_EQ(c.rate, 50.0);  // reported back
  EXPECT_DOUBLE_EQ(p.rate, 50.0);
  EXPECT_EQ(p.count, 4);
  EXPECT_EQ(r.applied, std::vector<std::string>{ "count" });
}

TEST(Reconfigure, CrossFieldValidationRefusesTheWholeSet)
{
  Params p;
  FakeConfig c;
  c.rate = 5.0;
  c.count = 6;
  const auto r = trolley::applyReconfigure(table(), c, p, [](const Params& q) {
    if (q.rate < q.count)
      throw std::invalid_argument("rate must be >= count");
  });
  EXPECT_TRUE(r.applied.empty());
  ASSERT_EQ(r.rejected.size(), 2u);
  EXPECT_EQ(r.rejected[0].key, "rate");
  EXPECT_EQ(r.rejected[1].key, "count");
  EXPECT_DOUBLE_EQ(c.rate, 50.0);
  EXPECT_EQ(c.count, 3);
  EXPECT_DOUBLE_EQ(p.rate, 50.0);
  EXPECT_EQ(p.count, 3);
}

TEST(Reconfigure, ConfigDefaultsListEveryKey)
{
  const auto d = trolley::configDefaults<FakeConfig>();
  ASSERT_EQ(d.size(), 5u);
  EXPECT_EQ(d[0].first, "rate");
  EXPECT_EQ(std::get<double>(d[0].second), 50.0);
  EXPECT_EQ(std::get<std::string>(d[3].second), "map");
}

// ---- validation helpers --------------------------------------------------------------------------

TEST(Validation, OneHelperForEveryCheck)
{
  EXPECT_EQ(errorOf([] { trolley::requirePositive(0.0, "rate"); }), "rate: must be > 0, got 0");
  EXPECT_EQ(errorOf([] { trolley::requirePositive(std::nan(""), "rate"); }), "rate: must be a finite number, got nan");
  EXPECT_EQ(errorOf([] { trolley::requireNonNegative(-1.0, "margin"); }), "margin: must be >= 0, got -1");
  EXPECT_EQ(errorOf([] { trolley::requireInRange(1.5, 0.0, 1.0, "speed_margin"); }),
            "speed_margin: must be in [0, 1], got 1.5");
  EXPECT_EQ(errorOf([] {
              trolley::requireInRange(0.0, trolley::Bounds{ 0.0, 1.0, true, false }, "x");
            }),
            "x: must be in (0, 1], got 0");
  EXPECT_EQ(errorOf([] { trolley::requireInRange(1, 2, 200, "horizon"); }), "horizon: must be in [2, 200], got 1");
  EXPECT_EQ(errorOf([] { trolley::requireAtLeast(0, 1, "max_iter"); }), "max_iter: must be >= 1, got 0");
  EXPECT_EQ(errorOf([] { trolley::requireFinite(INFINITY, "x"); }), "x: must be a finite number, got inf");
  EXPECT_EQ(errorOf([] { trolley::requireNonEmpty("", "frame_id"); }), "frame_id: must not be empty");
  EXPECT_DOUBLE_EQ(trolley::requirePositive(2.5, "ok"), 2.5);
}

// ---- angle wrapping: [-pi, pi) exactly as OMPL's SO2StateSpace::enforceBounds -----------------------

TEST(WrapAngle, HalfOpenAtPiAsOmplSo2)
{
  EXPECT_EQ(trolley::wrapAngle(M_PI), -M_PI);
  EXPECT_EQ(trolley::wrapAngle(-M_PI), -M_PI);
  EXPECT_EQ(trolley::wrapAngle(3.0 * M_PI), -M_PI);
  EXPECT_EQ(trolley::wrapAngle(0.5), 0.5);  // in range: unchanged, bit for bit
  EXPECT_EQ(trolley::wrapAngle(std::nextafter(M_PI, 0.0)), std::nextafter(M_PI, 0.0));
  EXPECT_NEAR(trolley::wrapAngle(-7.0), -7.0 + 2.0 * M_PI, 1e-15);
  EXPECT_NEAR(trolley::wrapAngle(7.0), 7.0 - 2.0 * M_PI, 1e-15);
  EXPECT_TRUE(std::isnan(trolley::wrapAngle(INFINITY)));
  for (double a = -20.0; a < 20.0; a += 0.37)
  {
    const double w = trolley::wrapAngle(a);
    EXPECT_GE(w, -M_PI);
    EXPECT_LT(w, M_PI);
    EXPECT_NEAR(std::remainder(w - a, 2.0 * M_PI), 0.0, 1e-12);
  }
}
