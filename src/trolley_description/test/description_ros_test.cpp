// rostest of launch/include/description.launch: the robot descriptions are on the parameter
// server, tf holds every link at the dimensions of config/assembly.yaml, and the gripper joint
// follows the bearing of /trolley/state.

#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <tf2/utils.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <trolley_msgs/AssemblyState.h>

#include <string>

namespace
{

const ros::Duration kWait(30.0);

geometry_msgs::TransformStamped lookup(tf2_ros::Buffer& tf, const std::string& parent, const std::string& child)
{
  std::string err;
  EXPECT_TRUE(tf.canTransform(parent, child, ros::Time(0), kWait, &err)) << parent << " -> " << child << ": " << err;
  return tf.lookupTransform(parent, child, ros::Time(0));
}

double param(const std::string& name)
{
  double v = 0.0;
  EXPECT_TRUE(ros::param::get("/trolley/assembly/" + name, v)) << name;
  return v;
}

class Description : public ::testing::Test
{
protected:
  static tf2_ros::Buffer* tf_;
  static tf2_ros::TransformListener* listener_;
  static void SetUpTestSuite()
  {
    tf_ = new tf2_ros::Buffer();
    listener_ = new tf2_ros::TransformListener(*tf_);
  }
  static void TearDownTestSuite()
  {
    delete listener_;
    delete tf_;
  }
};
tf2_ros::Buffer* Description::tf_ = nullptr;
tf2_ros::TransformListener* Description::listener_ = nullptr;

TEST_F(Description, RobotDescriptionsLoaded)
{
  for (const char* robot : { "leader", "follower" })
  {
    std::string urdf;
    ASSERT_TRUE(ros::param::get(std::string("/") + robot + "/robot_description", urdf)) << robot;
    EXPECT_NE(urdf.find(std::string("<robot name=\"") + robot + "\""), std::string::npos);
  }
}

TEST_F(Description, TfTreeMatchesAssembly)
{
  for (const std::string robot : { "leader", "follower" })
  {
    const auto lidar = lookup(*tf_, robot + "/base_link", robot + "/lidar");
    EXPECT_NEAR(lidar.transform.translation.x, param("lidar/" + robot + "/x"), 1e-6);
    EXPECT_NEAR(lidar.transform.translation.y, 0.0, 1e-6);
    EXPECT_NEAR(lidar.transform.translation.z, param("lidar/" + robot + "/z"), 1e-6);
    // moving joints appear thanks to joint_state_bridge
    const auto left = lookup(*tf_, robot + "/base_link", robot + "/left_wheel");
    EXPECT_NEAR(left.transform.translation.y, 0.5 * param("robot/wheel_separation"), 1e-6);
    EXPECT_NEAR(left.transform.translation.z, param("robot/wheel_radius"), 1e-6);
    const auto right = lookup(*tf_, robot + "/base_link", robot + "/right_wheel");
    EXPECT_NEAR(right.transform.translation.y, -0.5 * param("robot/wheel_separation"), 1e-6);
    lookup(*tf_, robot + "/base_link", robot + "/gripper");
  }
  const auto marker = lookup(*tf_, "leader/base_link", "leader/marker");
  EXPECT_NEAR(marker.transform.translation.x, 0.0, 1e-6);
  EXPECT_NEAR(marker.transform.translation.z, 0.5 * (param("marker/z_min") + param("marker/z_max")), 1e-6);
  std::string err;
  EXPECT_FALSE(tf_->canTransform("follower/base_link", "follower/marker", ros::Time(0), ros::Duration(0.0), &err));
}

TEST_F(Description, GripperFollowsBearing)
{
  ros::NodeHandle nh;
  ros::Publisher pub = nh.advertise<trolley_msgs::AssemblyState>("/trolley/state", 1, true);
  trolley_msgs::AssemblyState s;
  s.header.frame_id = "map";
  s.valid = true;
  s.phi_leader = 0.3;
  s.phi_follower = -0.2;
  pub.publish(s);
  for (const auto& [robot, expected] : { std::pair<std::string, double>{ "leader", -0.3 }, { "follower", 0.2 } })
  {
    bool seen = false;
    // joint_state_bridge republishes at its rate; read its joint states until the angle is applied
    for (int i = 0; i < 100 && !seen && ros::ok(); ++i)
    {
      const auto js = ros::topic::waitForMessage<sensor_msgs::JointState>("/" + robot + "/joint_states", nh, kWait);
      ASSERT_TRUE(js != nullptr);
      ASSERT_EQ(js->name.size(), 3u);
      ASSERT_EQ(js->position.size(), 3u);
      EXPECT_EQ(js->name[2], robot + "/gripper_joint");
      seen = std::abs(js->position[2] - expected) < 1e-9;
    }
    EXPECT_TRUE(seen) << robot << " gripper angle never became " << expected;
  }
  // an invalid state does not move the gripper
  s.valid = false;
  s.phi_leader = 1.0;
  pub.publish(s);
  const auto js = ros::topic::waitForMessage<sensor_msgs::JointState>("/leader/joint_states", nh, kWait);
  ASSERT_TRUE(js != nullptr);
  EXPECT_NEAR(js->position[2], -0.3, 1e-9);
}

}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_description_ros");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
