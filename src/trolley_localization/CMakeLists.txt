cmake_minimum_required(VERSION 3.10)
project(trolley_localization)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra -Werror)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(catkin REQUIRED COMPONENTS
  roscpp nodelet pluginlib tf2 tf2_ros message_filters geometry_msgs nav_msgs sensor_msgs std_srvs
  diagnostic_updater diagnostic_msgs trolley_common)
find_package(Eigen3 REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES trolley_localization_core trolley_localization_nodelet
  CATKIN_DEPENDS roscpp nodelet pluginlib tf2 tf2_ros message_filters geometry_msgs nav_msgs sensor_msgs std_srvs
                 diagnostic_updater diagnostic_msgs trolley_common
  DEPENDS EIGEN3)

# Core: plain C++ + Eigen + trolley_common's ROS-free headers; no ROS include paths.
# The scan matcher (scan2d, distance_field, scan_matcher) is shared with trolley_mapping.
add_library(trolley_localization_core src/scan2d.cpp src/distance_field.cpp src/scan_matcher.cpp
  src/motion_model.cpp src/particle_filter.cpp src/particle_reset.cpp src/localizer.cpp src/localizer_params.cpp)
target_include_directories(trolley_localization_core PUBLIC include ${EIGEN3_INCLUDE_DIRS}
  ${CMAKE_CURRENT_SOURCE_DIR}/../trolley_common/include)

# Nodelet: message, parameter and time conversion only.
add_library(trolley_localization_nodelet src/nodelet/localization_nodelet.cpp)
target_include_directories(trolley_localization_nodelet PRIVATE include ${catkin_INCLUDE_DIRS})
target_link_libraries(trolley_localization_nodelet trolley_localization_core ${catkin_LIBRARIES})
add_dependencies(trolley_localization_nodelet ${catkin_EXPORTED_TARGETS})

install(TARGETS trolley_localization_core trolley_localization_nodelet
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml bench.txt DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  foreach(t scan2d distance_field scan_matcher particle_filter global search)
    catkin_add_gtest(loc_test_${t} test/unit/test_${t}.cpp)
    target_include_directories(loc_test_${t} PRIVATE test/unit)
    target_link_libraries(loc_test_${t} trolley_localization_core GTest::gtest_main)
  endforeach()
  # Tables vs config/localization.yaml (yaml-cpp; no ROS).
  find_package(yaml-cpp REQUIRED)
  catkin_add_gtest(loc_test_param_drift test/unit/test_param_drift.cpp)
  target_include_directories(loc_test_param_drift PRIVATE src/nodelet ${YAML_CPP_INCLUDE_DIR})
  target_compile_definitions(loc_test_param_drift PRIVATE TROLLEY_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../config")
  target_link_libraries(loc_test_param_drift trolley_localization_core ${YAML_CPP_LIBRARIES} GTest::gtest_main)
  find_package(rostest REQUIRED)
  add_rostest(test/localization_nodelet.test DEPENDENCIES trolley_localization_nodelet)
  add_rostest(test/bad_params.test DEPENDENCIES trolley_localization_nodelet)
endif()

# Benchmark (cores only): the localizer on the simulator's ROS-free core.
# trolley_sim's core: its target in a single-project build, else the exported library.
if(TARGET trolley_sim_core)
  set(TROLLEY_LOC_SIM_CORE trolley_sim_core)
else()
  find_package(trolley_sim REQUIRED)
  set(TROLLEY_LOC_SIM_CORE ${trolley_sim_LIBRARIES})
  set(TROLLEY_LOC_SIM_INCLUDE ${trolley_sim_INCLUDE_DIRS})
endif()
if(TROLLEY_LOC_SIM_CORE)
  add_executable(loc_bench bench/loc_bench.cpp)
  target_include_directories(loc_bench PRIVATE ${TROLLEY_LOC_SIM_INCLUDE})
  target_link_libraries(loc_bench trolley_localization_core ${TROLLEY_LOC_SIM_CORE})
  target_compile_definitions(loc_bench PRIVATE TROLLEY_LOC_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  install(TARGETS loc_bench RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()
