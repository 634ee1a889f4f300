cmake_minimum_required(VERSION 3.10)
project(trolley_obstacle_detect)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra -Werror)

find_package(catkin REQUIRED COMPONENTS roscpp nodelet pluginlib sensor_msgs nav_msgs tf2 tf2_ros tf2_eigen
  diagnostic_updater dynamic_reconfigure pcl_conversions trolley_msgs trolley_common)
find_package(Eigen3 REQUIRED)
find_package(PCL 1.10 REQUIRED COMPONENTS common search kdtree segmentation)

generate_dynamic_reconfigure_options(cfg/Detector.cfg)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES trolley_obstacle_detect_core trolley_obstacle_detect_nodelet
  CATKIN_DEPENDS roscpp nodelet pluginlib sensor_msgs nav_msgs tf2 tf2_ros tf2_eigen diagnostic_updater
    dynamic_reconfigure pcl_conversions trolley_msgs trolley_common
  DEPENDS EIGEN3 PCL)

# Core (PCL + Eigen, no ROS): background subtraction, clustering, tracking.
add_library(trolley_obstacle_detect_core src/background.cpp src/tracker.cpp src/detector.cpp src/detector_params.cpp)
target_include_directories(trolley_obstacle_detect_core PUBLIC include ${trolley_common_INCLUDE_DIRS})
target_include_directories(trolley_obstacle_detect_core SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS})
target_compile_definitions(trolley_obstacle_detect_core PUBLIC ${PCL_DEFINITIONS})
target_link_libraries(trolley_obstacle_detect_core ${PCL_LIBRARIES})

# Synthetic scenes for tests and the benchmark (plain C++).
add_library(trolley_obstacle_detect_synthetic src/synthetic_scene.cpp)
target_link_libraries(trolley_obstacle_detect_synthetic trolley_obstacle_detect_core)

# Nodelet: message, tf and parameter adapter.
add_library(trolley_obstacle_detect_nodelet src/obstacle_detect_nodelet.cpp)
target_include_directories(trolley_obstacle_detect_nodelet PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(trolley_obstacle_detect_nodelet trolley_obstacle_detect_core ${catkin_LIBRARIES})
add_dependencies(trolley_obstacle_detect_nodelet ${PROJECT_NAME}_gencfg ${catkin_EXPORTED_TARGETS})

# Benchmark: `rosrun trolley_obstacle_detect obstacle_bench` prints one JSON line.
add_executable(obstacle_bench src/obstacle_bench.cpp)
target_link_libraries(obstacle_bench trolley_obstacle_detect_synthetic trolley_obstacle_detect_core)

install(TARGETS trolley_obstacle_detect_core trolley_obstacle_detect_synthetic trolley_obstacle_detect_nodelet
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(TARGETS obstacle_bench RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml bench.txt DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_tracker test/unit/test_tracker.cpp)
  target_link_libraries(test_tracker trolley_obstacle_detect_core GTest::gtest_main)
  catkin_add_gtest(test_detector test/unit/test_detector.cpp)
  target_link_libraries(test_detector trolley_obstacle_detect_synthetic trolley_obstacle_detect_core GTest::gtest_main)

  # Tables vs cfg/Detector.cfg (the generated DetectorConfig) and config/obstacles.yaml.
  find_package(yaml-cpp REQUIRED)
  catkin_add_gtest(test_obstacle_param_drift test/unit/test_param_drift.cpp)
  target_include_directories(test_obstacle_param_drift PRIVATE include ${catkin_INCLUDE_DIRS}
                             ${CATKIN_DEVEL_PREFIX}/include ${YAML_CPP_INCLUDE_DIR})
  target_compile_definitions(test_obstacle_param_drift PRIVATE TROLLEY_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../config")
  target_link_libraries(test_obstacle_param_drift trolley_obstacle_detect_core ${catkin_LIBRARIES} ${YAML_CPP_LIBRARIES}
                        GTest::gtest_main)
  add_dependencies(test_obstacle_param_drift ${PROJECT_NAME}_gencfg)
  find_package(rostest REQUIRED)
  add_rostest_gtest(test_obstacle_node test/obstacles.test test/obstacle_node_test.cpp)
  target_include_directories(test_obstacle_node PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_obstacle_node trolley_obstacle_detect_synthetic ${catkin_LIBRARIES} GTest::gtest)
  add_dependencies(test_obstacle_node ${catkin_EXPORTED_TARGETS})
endif()
