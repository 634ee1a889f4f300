cmake_minimum_required(VERSION 3.10)
project(trolley_common)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra -Werror)
find_package(catkin REQUIRED COMPONENTS roscpp nav_msgs geometry_msgs nodelet rosgraph_msgs tf2 tf2_geometry_msgs)
catkin_package(INCLUDE_DIRS include CATKIN_DEPENDS roscpp nav_msgs geometry_msgs tf2 tf2_geometry_msgs)
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION}
        PATTERN "param_drift.h" EXCLUDE)  # test support (yaml-cpp), used by the drift tests only
# One-shot nodelet loader for launch files (see src/spawn_nodelet.cpp).
add_executable(spawn_nodelet src/spawn_nodelet.cpp)
target_include_directories(spawn_nodelet PRIVATE include ${catkin_INCLUDE_DIRS})
target_link_libraries(spawn_nodelet ${catkin_LIBRARIES})
install(TARGETS spawn_nodelet RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
if(CATKIN_ENABLE_TESTING)
  # Core headers only: no ROS include paths, so a ROS include would fail to compile here.
  catkin_add_gtest(test_common test/unit/test_common.cpp)
  target_include_directories(test_common PRIVATE include)
  target_link_libraries(test_common GTest::gtest_main)
  # Strict parameter reading and the assembly reader: xmlrpcpp's value type only, no master
  # (xmlrpcpp comes with roscpp, whose Debian package libroscpp-dev depends on libxmlrpcpp-dev).
  find_package(xmlrpcpp REQUIRED)
  catkin_add_gtest(test_params test/unit/test_params.cpp)
  target_include_directories(test_params PRIVATE include ${xmlrpcpp_INCLUDE_DIRS})
  target_link_libraries(test_params ${xmlrpcpp_LIBRARIES} GTest::gtest_main)
  # The parameter table, generic reconfigure, validation helpers, angle wrapping: no ROS include path.
  find_package(yaml-cpp REQUIRED)
  catkin_add_gtest(test_param_table test/unit/test_param_table.cpp)
  target_include_directories(test_param_table PRIVATE include ${YAML_CPP_INCLUDE_DIR})
  target_link_libraries(test_param_table ${YAML_CPP_LIBRARIES} GTest::gtest_main)
endif()
# Cloud layout and coverage checks (include/trolley_common/cloud_layout.h: header only, no ROS, no PCL).
if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_cloud_layout test/unit/test_cloud_layout.cpp)
  target_include_directories(test_cloud_layout PRIVATE include)
  target_link_libraries(test_cloud_layout GTest::gtest_main)
endif()
