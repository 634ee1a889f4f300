cmake_minimum_required(VERSION 3.10)
project(trolley_ekf)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra -Werror)

find_package(catkin REQUIRED COMPONENTS
  roscpp nodelet pluginlib tf2 tf2_ros geometry_msgs nav_msgs diagnostic_updater diagnostic_msgs
  trolley_msgs trolley_common)
find_package(Eigen3 REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES trolley_ekf_core
  CATKIN_DEPENDS roscpp nodelet pluginlib tf2 tf2_ros geometry_msgs nav_msgs diagnostic_updater
                 diagnostic_msgs trolley_msgs trolley_common
  DEPENDS EIGEN3)

# Core: Eigen + the header-only geometry of trolley_common (wrapAngle); no ROS, no catkin libraries.
add_library(trolley_ekf_core src/tandem_model.cpp src/async_filter.cpp src/ekf_params.cpp src/sensor_health.cpp)
target_include_directories(trolley_ekf_core PUBLIC include ${EIGEN3_INCLUDE_DIRS})
target_include_directories(trolley_ekf_core PUBLIC ${trolley_common_INCLUDE_DIRS})

# Nodelet: message, parameter and time conversion only.
add_library(trolley_ekf_nodelet src/ekf_nodelet.cpp)
target_include_directories(trolley_ekf_nodelet PRIVATE include ${catkin_INCLUDE_DIRS})
target_link_libraries(trolley_ekf_nodelet trolley_ekf_core ${catkin_LIBRARIES})
add_dependencies(trolley_ekf_nodelet ${catkin_EXPORTED_TARGETS})

add_executable(ekf_bench bench/ekf_bench.cpp)
target_include_directories(ekf_bench PRIVATE test/unit)
target_link_libraries(ekf_bench trolley_ekf_core)

install(TARGETS trolley_ekf_core trolley_ekf_nodelet ekf_bench
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml bench.txt DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  include_directories(test/unit)
  catkin_add_gtest(test_tandem_model test/unit/test_tandem_model.cpp)
  target_link_libraries(test_tandem_model trolley_ekf_core GTest::gtest_main)
  catkin_add_gtest(test_async_filter test/unit/test_async_filter.cpp)
  target_link_libraries(test_async_filter trolley_ekf_core GTest::gtest_main)
  catkin_add_gtest(test_scenarios test/unit/test_scenarios.cpp)
  target_link_libraries(test_scenarios trolley_ekf_core GTest::gtest_main)
  catkin_add_gtest(test_sensor_health test/unit/test_sensor_health.cpp)
  target_link_libraries(test_sensor_health trolley_ekf_core GTest::gtest_main)
  # Tables vs config/ekf.yaml (yaml-cpp; no ROS).
  find_package(yaml-cpp REQUIRED)
  catkin_add_gtest(test_ekf_param_drift test/unit/test_param_drift.cpp)
  target_include_directories(test_ekf_param_drift PRIVATE ${YAML_CPP_INCLUDE_DIR})
  target_compile_definitions(test_ekf_param_drift PRIVATE TROLLEY_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../config")
  target_link_libraries(test_ekf_param_drift trolley_ekf_core ${YAML_CPP_LIBRARIES} GTest::gtest_main)
  add_rostest(test/ekf_nodelet.test)
  add_rostest(test/bad_params.test)
endif()
