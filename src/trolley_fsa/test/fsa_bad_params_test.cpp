// rostest: every bad start-up parameter of the FSA nodelet makes its load fail with a FATAL that
// names the key (common rule: NODELET_FATAL, then onInit() throws; the manager answers success = false).
#include <gtest/gtest.h>
#include <nodelet/NodeletLoad.h>
#include <nodelet/NodeletUnload.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>

#include <limits>
#include <mutex>
#include <string>
#include <vector>

namespace
{
class FsaBadParamsTest : public ::testing::Test
{
protected:
  void SetUp() override
  {
    // rostest runs no rosout node: listen to /rosout itself, once connected to the manager's
    // publisher (the test node's own /rosout counts as the first one).
    ASSERT_TRUE(ros::service::waitForService("/fsa_bad_manager/load_nodelet", ros::Duration(20.0)));
    rosout_sub_ = nh_.subscribe("/rosout", 100, &FsaBadParamsTest::logCb, this);
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(20.0);
    while (ros::ok() && rosout_sub_.getNumPublishers() < 2 && ros::WallTime::now() < deadline)
      ros::WallDuration(0.01).sleep();
    ASSERT_GE(rosout_sub_.getNumPublishers(), 2u) << "not connected to the manager's /rosout";
  }

  void logCb(const rosgraph_msgs::Log::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (msg->level == rosgraph_msgs::Log::FATAL)
      fatals_.push_back(msg->msg);
  }

  /// Loads an FSA nodelet named `name` (its private parameters set before); true on success, as
  /// trolley_common/spawn_nodelet judges it.
  bool load(const std::string& name)
  {
    nodelet::NodeletLoad srv;
    srv.request.name = name;
    srv.request.type = "trolley_fsa/FsaNodelet";
    // nodelet's loader answers a failed load with a failed call (and success = false).
    return ros::service::call("/fsa_bad_manager/load_nodelet", srv) && srv.response.success;
  }

  /// Waits (wall time, bounded) for a FATAL containing every string in `what`.
  bool fatalSays(const std::vector<std::string>& what)
  {
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(10.0);
    while (ros::ok() && ros::WallTime::now() < deadline)
    {
      ros::spinOnce();
      {
        std::lock_guard<std::mutex> lock(mutex_);
        for (const std::string& f : fatals_)
        {
          bool all = true;
          for (const std::string& w : what)
            all = all && f.find(w) != std::string::npos;
          if (all)
            return true;
        }
      }
      ros::WallDuration(0.02).sleep();
    }
    return false;
  }

  ros::NodeHandle nh_;
  ros::Subscriber rosout_sub_;
  std::mutex mutex_;
  std::vector<std::string> fatals_;
};

TEST_F(FsaBadParamsTest, NonNumericValueIsFatalNamingTheKey)
{
  ros::param::set("/fsa_abc/protective_distance", std::string("abc"));
  EXPECT_FALSE(load("/fsa_abc"));
  EXPECT_TRUE(fatalSays({ "'protective_distance'", "must be a number", "abc" }));
}

TEST_F(FsaBadParamsTest, NanIsFatalNamingTheKey)
{
  ros::param::set("/fsa_nan/warning_distance", std::numeric_limits<double>::quiet_NaN());
  EXPECT_FALSE(load("/fsa_nan"));
  EXPECT_TRUE(fatalSays({ "'warning_distance'" }));
}

TEST_F(FsaBadParamsTest, ProtectiveBeyondWarningIsFatal)
{
  ros::param::set("/fsa_fields/protective_distance", 1.5);
  ros::param::set("/fsa_fields/warning_distance", 1.0);
  EXPECT_FALSE(load("/fsa_fields"));
  EXPECT_TRUE(fatalSays({ "'warning_distance'", "must exceed protective_distance" }));
}

/// Issue 19: a social distance inside the protective field would stop every pass; pass_people is a bool.
TEST_F(FsaBadParamsTest, SocialDistanceInsideTheProtectiveFieldIsFatal)
{
  ros::param::set("/fsa_social/social_distance", 0.45);  // <= protective 0.4 + hysteresis 0.1
  EXPECT_FALSE(load("/fsa_social"));
  EXPECT_TRUE(fatalSays({ "'social_distance'", "must exceed protective_distance + field_hysteresis" }));
  ros::param::set("/fsa_pass/pass_people", std::string("yes"));
  EXPECT_FALSE(load("/fsa_pass"));
  EXPECT_TRUE(fatalSays({ "'pass_people'" }));
}

TEST_F(FsaBadParamsTest, WrongTypeOfBooleanAndRateAreFatal)
{
  ros::param::set("/fsa_bool/ignore_static", 3);
  EXPECT_FALSE(load("/fsa_bool"));
  EXPECT_TRUE(fatalSays({ "'ignore_static'" }));
  ros::param::set("/fsa_rate/rate", 0.0);
  EXPECT_FALSE(load("/fsa_rate"));
  EXPECT_TRUE(fatalSays({ "'rate'" }));
}

TEST_F(FsaBadParamsTest, ValidParametersLoad)
{
  ros::param::set("/fsa_good/protective_distance", 0.5);
  ros::param::set("/fsa_good/warning_distance", 1);  // an integer is a number too
  EXPECT_TRUE(load("/fsa_good"));
  nodelet::NodeletUnload srv;
  srv.request.name = "/fsa_good";
  EXPECT_TRUE(ros::service::call("/fsa_bad_manager/unload_nodelet", srv));
}
}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "fsa_bad_params_test");
  return RUN_ALL_TESTS();
}
