cmake_minimum_required(VERSION 3.10)
project(trolley_marker_detect)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra -Werror)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(catkin REQUIRED COMPONENTS
  roscpp nodelet pluginlib sensor_msgs geometry_msgs tf2_ros tf2_eigen diagnostic_updater
  dynamic_reconfigure trolley_msgs trolley_common)
find_package(Eigen3 REQUIRED)
# Only the components the core uses: keeps PCL's include/link set (and build time) small.
find_package(PCL 1.10 REQUIRED COMPONENTS common search kdtree segmentation)

generate_dynamic_reconfigure_options(cfg/MarkerDetect.cfg)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES trolley_marker_detect_core trolley_marker_detect_synth
  CATKIN_DEPENDS roscpp nodelet pluginlib sensor_msgs geometry_msgs tf2_ros tf2_eigen diagnostic_updater
    dynamic_reconfigure trolley_msgs trolley_common
  DEPENDS EIGEN3)

# Plain C++: cloud view and the synthetic OS1-128 generator (no ROS, no PCL).
add_library(trolley_marker_detect_synth src/cloud_view.cpp src/synthetic_os1.cpp)
target_include_directories(trolley_marker_detect_synth PUBLIC include ${trolley_common_INCLUDE_DIRS})

# Core: the detector; PCL (and its headers) only here, in one translation unit.
add_library(trolley_marker_detect_core src/marker_detector.cpp src/circle_fit.cpp src/marker_params.cpp)
target_include_directories(trolley_marker_detect_core PUBLIC include)
target_include_directories(trolley_marker_detect_core SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIRS})
target_include_directories(trolley_marker_detect_core SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(trolley_marker_detect_core PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(trolley_marker_detect_core trolley_marker_detect_synth ${PCL_LIBRARIES})

# Nodelet: adapts messages, parameters, tf and time. No PCL header.
add_library(trolley_marker_detect_nodelet src/marker_detect_nodelet.cpp)
target_include_directories(trolley_marker_detect_nodelet PRIVATE include ${catkin_INCLUDE_DIRS})
target_link_libraries(trolley_marker_detect_nodelet trolley_marker_detect_core ${catkin_LIBRARIES})
add_dependencies(trolley_marker_detect_nodelet ${PROJECT_NAME}_gencfg ${catkin_EXPORTED_TARGETS})
target_include_directories(trolley_marker_detect_nodelet PRIVATE ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION})

add_executable(marker_bench src/marker_bench.cpp)
target_link_libraries(marker_bench trolley_marker_detect_core)

install(TARGETS trolley_marker_detect_synth trolley_marker_detect_core trolley_marker_detect_nodelet
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(TARGETS marker_bench RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml bench.txt DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  find_package(rosgraph_msgs REQUIRED)
  find_package(diagnostic_msgs REQUIRED)
  # Tables vs cfg/MarkerDetect.cfg (the generated MarkerDetectConfig) and config/marker.yaml.
  find_package(yaml-cpp REQUIRED)
  catkin_add_gtest(test_marker_param_drift test/unit/test_param_drift.cpp)
  target_include_directories(test_marker_param_drift PRIVATE include ${catkin_INCLUDE_DIRS}
                             ${CATKIN_DEVEL_PREFIX}/include ${YAML_CPP_INCLUDE_DIR})
  target_compile_definitions(test_marker_param_drift PRIVATE TROLLEY_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../config")
  target_link_libraries(test_marker_param_drift trolley_marker_detect_core ${catkin_LIBRARIES} ${YAML_CPP_LIBRARIES}
                        GTest::gtest_main)
  add_dependencies(test_marker_param_drift ${PROJECT_NAME}_gencfg)
  catkin_add_gtest(test_marker_detector test/unit/test_marker_detector.cpp)
  target_link_libraries(test_marker_detector trolley_marker_detect_core GTest::gtest_main)
  catkin_add_gtest(test_synthetic_os1 test/unit/test_synthetic_os1.cpp)
  target_link_libraries(test_synthetic_os1 trolley_marker_detect_synth GTest::gtest_main)

  add_rostest_gtest(test_marker_detect_node test/marker_detect.test test/marker_detect_node_test.cpp)
  target_include_directories(test_marker_detect_node PRIVATE include ${catkin_INCLUDE_DIRS}
    ${rosgraph_msgs_INCLUDE_DIRS} ${diagnostic_msgs_INCLUDE_DIRS})
  target_link_libraries(test_marker_detect_node trolley_marker_detect_synth ${catkin_LIBRARIES} GTest::gtest)
  add_dependencies(test_marker_detect_node ${catkin_EXPORTED_TARGETS})
endif()
