// Parses urdf/{leader,follower,trolley}.urdf with urdfdom and checks the links, joints and
// dimensions the rest of the stack relies on against config/assembly.yaml.

#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <memory>
#include <string>

namespace
{

const std::string kRoot = TROLLEY_ROOT;
constexpr double kTol = 1e-6;  // [m], [rad]: the URDFs print 6 decimals

YAML::Node assembly()
{
  return YAML::LoadFile(kRoot + "/config/assembly.yaml");
}

urdf::ModelInterfaceSharedPtr parse(const std::string& name)
{
  const std::string path = kRoot + "/urdf/" + name + ".urdf";
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(path);
  EXPECT_TRUE(model != nullptr) << "cannot parse " << path;
  return model;
}

template <class T>
std::shared_ptr<T> collisionGeometry(const urdf::ModelInterfaceSharedPtr& m, const std::string& link)
{
  urdf::LinkConstSharedPtr l = m->getLink(link);
  if (!l || !l->collision || !l->collision->geometry)
    return nullptr;
  return std::dynamic_pointer_cast<T>(l->collision->geometry);
}

urdf::JointConstSharedPtr expectJoint(const urdf::ModelInterfaceSharedPtr& m, const std::string& name, int type,
                                      const std::string& parent, const std::string& child)
{
  urdf::JointConstSharedPtr j = m->getJoint(name);
  EXPECT_TRUE(j != nullptr) << "missing joint " << name;
  if (!j)
    return j;
  EXPECT_EQ(j->type, type) << name;
  EXPECT_EQ(j->parent_link_name, parent) << name;
  EXPECT_EQ(j->child_link_name, child) << name;
  return j;
}

void expectVec(const urdf::Vector3& v, double x, double y, double z, const std::string& what)
{
  EXPECT_NEAR(v.x, x, kTol) << what;
  EXPECT_NEAR(v.y, y, kTol) << what;
  EXPECT_NEAR(v.z, z, kTol) << what;
}

class RobotUrdf : public ::testing::TestWithParam<std::string>
{};

TEST_P(RobotUrdf, LinksCarryThePrefixAndTreeIsRooted)
{
  const std::string robot = GetParam();
  const auto m = parse(robot);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->getName(), robot);
  ASSERT_TRUE(m->getRoot());
  EXPECT_EQ(m->getRoot()->name, robot + "/base_link");
  for (const char* l : { "base_link", "left_wheel", "right_wheel", "gripper", "lidar", "front_caster", "rear_caster" })
    EXPECT_TRUE(m->getLink(robot + "/" + l) != nullptr) << robot << "/" << l;
  for (const auto& [name, link] : m->links_)
    EXPECT_EQ(name.rfind(robot + "/", 0), 0u) << "link without the robot prefix: " << name;
  for (const auto& [name, joint] : m->joints_)
    EXPECT_EQ(name.rfind(robot + "/", 0), 0u) << "joint without the robot prefix: " << name;
  if (robot == "leader")
    EXPECT_TRUE(m->getLink("leader/marker") != nullptr);
  else
    EXPECT_TRUE(m->getLink(robot + "/marker") == nullptr) << "only the leader carries the marker";
}

TEST_P(RobotUrdf, DifferentialDriveMatchesAssembly)
{
  const std::string robot = GetParam();
  const auto m = parse(robot);
  ASSERT_TRUE(m);
  const YAML::Node a = assembly();
  const double r = a["robot"]["wheel_radius"].as<double>();
  const double sep = a["robot"]["wheel_separation"].as<double>();
  for (const auto& [side, sign] : { std::pair<std::string, double>{ "left", 1.0 }, { "right", -1.0 } })
  {
    const auto j = expectJoint(m, robot + "/" + side + "_wheel_joint", urdf::Joint::CONTINUOUS, robot + "/base_link",
                               robot + "/" + side + "_wheel");
    ASSERT_TRUE(j);
    // on the axle through the rotation centre, left at +y, touching the floor; axis +y so that
    // positive wheel speed drives forward
    expectVec(j->parent_to_joint_origin_transform.position, 0.0, sign * 0.5 * sep, r, j->name + " origin");
    expectVec(j->axis, 0.0, 1.0, 0.0, j->name + " axis");
    const auto cyl = collisionGeometry<urdf::Cylinder>(m, robot + "/" + side + "_wheel");
    ASSERT_TRUE(cyl) << side << " wheel needs a cylinder collision";
    EXPECT_NEAR(cyl->radius, r, kTol);
  }
  const auto chassis = collisionGeometry<urdf::Box>(m, robot + "/base_link");
  ASSERT_TRUE(chassis);
  EXPECT_NEAR(chassis->dim.x, a["robot"]["length"].as<double>(), kTol);
  EXPECT_NEAR(chassis->dim.y, a["robot"]["width"].as<double>(), kTol);
  const auto origin = m->getLink(robot + "/base_link")->collision->origin.position;
  EXPECT_NEAR(origin.x, 0.0, kTol) << "chassis footprint is centred on base_link";
  EXPECT_NEAR(origin.y, 0.0, kTol);
  for (const char* c : { "front_caster", "rear_caster" })
  {
    const auto j = expectJoint(m, robot + "/" + c + "_joint", urdf::Joint::FIXED, robot + "/base_link",
                               robot + "/" + c);
    const auto s = collisionGeometry<urdf::Sphere>(m, robot + "/" + c);
    ASSERT_TRUE(j && s);
    EXPECT_NEAR(j->parent_to_joint_origin_transform.position.z, s->radius, kTol) << c << " touches the floor";
  }
}

TEST_P(RobotUrdf, PassiveGripperAtRotationCentre)
{
  const std::string robot = GetParam();
  const auto m = parse(robot);
  ASSERT_TRUE(m);
  const double limit = assembly()["bearing_limit"].as<double>();
  const auto j = expectJoint(m, robot + "/gripper_joint", urdf::Joint::REVOLUTE, robot + "/base_link",
                             robot + "/gripper");
  ASSERT_TRUE(j);
  const auto& p = j->parent_to_joint_origin_transform.position;
  EXPECT_NEAR(p.x, 0.0, kTol);
  EXPECT_NEAR(p.y, 0.0, kTol);
  EXPECT_GT(p.z, 0.0);
  expectVec(j->axis, 0.0, 0.0, 1.0, "gripper axis");
  ASSERT_TRUE(j->limits);
  EXPECT_NEAR(j->limits->lower, -limit, kTol);
  EXPECT_NEAR(j->limits->upper, limit, kTol);
  EXPECT_DOUBLE_EQ(j->limits->effort, 0.0) << "the gripper joint is passive";
}

TEST_P(RobotUrdf, LidarMountMatchesAssemblyAndSeesOverTheStack)
{
  const std::string robot = GetParam();
  const auto m = parse(robot);
  ASSERT_TRUE(m);
  const YAML::Node a = assembly();
  const auto j = expectJoint(m, robot + "/lidar_joint", urdf::Joint::FIXED, robot + "/base_link", robot + "/lidar");
  ASSERT_TRUE(j);
  const double x = a["lidar"][robot]["x"].as<double>();
  const double z = a["lidar"][robot]["z"].as<double>();
  expectVec(j->parent_to_joint_origin_transform.position, x, 0.0, z, "lidar mount");
  const auto& q = j->parent_to_joint_origin_transform.rotation;
  EXPECT_NEAR(q.w * q.w, 1.0, kTol) << "lidar frame aligned with base_link";
  const auto housing = collisionGeometry<urdf::Cylinder>(m, robot + "/lidar");
  ASSERT_TRUE(housing);
  EXPECT_GT(z - 0.5 * housing->length, a["trolley"]["height"].as<double>())
      << "the LiDAR must sit above the trolley stack";
}

INSTANTIATE_TEST_SUITE_P(Robots, RobotUrdf, ::testing::Values("leader", "follower"));

TEST(LeaderUrdf, MarkerCylinderAtRotationCentre)
{
  const auto m = parse("leader");
  ASSERT_TRUE(m);
  const YAML::Node mk = assembly()["marker"];
  const double z_min = mk["z_min"].as<double>(), z_max = mk["z_max"].as<double>();
  const auto j = expectJoint(m, "leader/marker_joint", urdf::Joint::FIXED, "leader/base_link", "leader/marker");
  ASSERT_TRUE(j);
  expectVec(j->parent_to_joint_origin_transform.position, 0.0, 0.0, 0.5 * (z_min + z_max), "marker centre");
  const auto cyl = collisionGeometry<urdf::Cylinder>(m, "leader/marker");
  ASSERT_TRUE(cyl);
  EXPECT_NEAR(cyl->radius, mk["radius"].as<double>(), kTol);
  EXPECT_NEAR(cyl->length, z_max - z_min, kTol);
  expectVec(m->getLink("leader/marker")->collision->origin.position, 0.0, 0.0, 0.0, "marker collision origin");
}

TEST(TrolleyUrdf, DimensionsAndNestingPitch)
{
  const auto m = parse("trolley");
  ASSERT_TRUE(m);
  const YAML::Node t = assembly()["trolley"];
  ASSERT_TRUE(m->getRoot());
  EXPECT_EQ(m->getRoot()->name, "trolley/base_link");
  const auto body = collisionGeometry<urdf::Box>(m, "trolley/base_link");
  ASSERT_TRUE(body);
  EXPECT_NEAR(body->dim.y, t["width"].as<double>(), kTol);
  const double top = m->getLink("trolley/base_link")->collision->origin.position.z + 0.5 * body->dim.z;
  EXPECT_NEAR(top, t["height"].as<double>(), kTol);
  const auto j = expectJoint(m, "trolley/nested_joint", urdf::Joint::FIXED, "trolley/base_link", "trolley/nested");
  ASSERT_TRUE(j);
  expectVec(j->parent_to_joint_origin_transform.position, -t["nesting_pitch"].as<double>(), 0.0, 0.0,
            "next nested trolley");
}

TEST(AssemblyTable, StackLengthFollowsNestingPitch)
{
  // kappa(N) = 1.013 + pitch * N (DESIGN.md): consecutive entries differ by the URDF's pitch
  const YAML::Node a = assembly();
  const YAML::Node table = a["stack_length_table"];
  const double pitch = a["trolley"]["nesting_pitch"].as<double>();
  ASSERT_GE(table.size(), 8u);
  for (std::size_t i = 1; i < table.size(); ++i)
    EXPECT_NEAR(table[i].as<double>() - table[i - 1].as<double>(), pitch, 1e-3);
}

}  // namespace

namespace
{

// The committed URDFs are what urdf/generate_urdf.py writes from config/assembly.yaml.
TEST(UrdfFiles, UpToDateWithGenerator)
{
  const std::string cmd = "/usr/bin/python3 " + kRoot + "/urdf/generate_urdf.py --check > /dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << "run urdf/generate_urdf.py";
}

}  // namespace
