cmake_minimum_required(VERSION 3.10)
project(trolley_mapping)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra -Werror)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(catkin REQUIRED COMPONENTS
  roscpp nodelet pluginlib nav_msgs sensor_msgs geometry_msgs tf2 tf2_ros tf2_msgs tf2_geometry_msgs std_srvs
  rosbag_storage trolley_common trolley_map_server trolley_sim trolley_localization)
find_package(Eigen3 REQUIRED)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)

catkin_package(INCLUDE_DIRS include LIBRARIES trolley_mapping_core
               CATKIN_DEPENDS trolley_common trolley_map_server trolley_localization trolley_sim
               DEPENDS EIGEN3)

# Sibling cores (no ROS): their targets in a single-project build, else the exported libraries.
if(TARGET trolley_map_server_core)
  set(MAPPING_MAP_LOADER trolley_map_server_core)
else()
  set(MAPPING_MAP_LOADER ${trolley_map_server_LIBRARIES})
endif()
if(TARGET trolley_localization_core)
  set(MAPPING_LOC_CORE trolley_localization_core)
else()
  set(MAPPING_LOC_CORE ${trolley_localization_LIBRARIES})
endif()
if(TARGET trolley_sim_core)
  set(MAPPING_SIM_CORE trolley_sim_core)
else()
  set(MAPPING_SIM_CORE ${trolley_sim_LIBRARIES})
endif()
set(MAPPING_SIBLING_INCLUDE
  ${CMAKE_CURRENT_SOURCE_DIR}/../trolley_common/include
  ${CMAKE_CURRENT_SOURCE_DIR}/../trolley_map_server/include
  ${CMAKE_CURRENT_SOURCE_DIR}/../trolley_localization/include
  ${CMAKE_CURRENT_SOURCE_DIR}/../trolley_sim/include)

# Core: Eigen, Ceres and the ROS-free headers of trolley_common; no ROS include path.
add_library(trolley_mapping_core
  src/core/log_odds_grid.cpp src/core/map_writer.cpp src/core/correlative_matcher.cpp
  src/core/pose_graph.cpp src/core/refine.cpp src/core/mapper.cpp src/core/evaluation.cpp
  src/core/odometry_buffer.cpp src/core/yaml_params.cpp src/core/column_scan.cpp
  src/core/mapping_params.cpp)
target_include_directories(trolley_mapping_core PUBLIC include ${MAPPING_SIBLING_INCLUDE} ${EIGEN3_INCLUDE_DIR})
target_link_libraries(trolley_mapping_core ${MAPPING_LOC_CORE} Ceres::ceres yaml-cpp)
set_target_properties(trolley_mapping_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The simulated mapping drive (no ROS): trolley_sim's world, people and LiDAR.
add_library(trolley_mapping_drive src/core/mapping_drive.cpp)
target_link_libraries(trolley_mapping_drive trolley_mapping_core ${MAPPING_SIM_CORE} ${MAPPING_MAP_LOADER} yaml-cpp)

# Tools: rosbag in and out, ROS message types; the algorithm is the core's.
add_executable(build_map src/tools/build_map.cpp src/tools/bag_input.cpp)
target_include_directories(build_map PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(build_map trolley_mapping_core ${MAPPING_MAP_LOADER} ${catkin_LIBRARIES})
add_dependencies(build_map ${catkin_EXPORTED_TARGETS})

# Online mapping nodelet: adapts only.
add_library(trolley_mapping_nodelet src/nodelet/mapping_nodelet.cpp)
target_include_directories(trolley_mapping_nodelet PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(trolley_mapping_nodelet trolley_mapping_core ${catkin_LIBRARIES})
add_dependencies(trolley_mapping_nodelet ${catkin_EXPORTED_TARGETS})

add_executable(sim_mapping_drive src/tools/sim_mapping_drive.cpp)
target_include_directories(sim_mapping_drive PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(sim_mapping_drive trolley_mapping_drive ${catkin_LIBRARIES})
target_compile_definitions(sim_mapping_drive PRIVATE TROLLEY_MAPPING_MAPS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../maps")

install(TARGETS trolley_mapping_core trolley_mapping_drive trolley_mapping_nodelet build_map sim_mapping_drive
        ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml README.md DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY launch doc DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  foreach(t test_log_odds_grid test_correlative_matcher test_pose_graph test_mapper test_column_scan
            test_intermediate_closure)
    catkin_add_gtest(mapping_${t} test/unit/${t}.cpp WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(mapping_${t} trolley_mapping_core ${MAPPING_MAP_LOADER} GTest::gtest_main)
    target_compile_definitions(mapping_${t} PRIVATE TROLLEY_MAPS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../maps")
  endforeach()
  catkin_add_gtest(mapping_test_param_drift test/unit/test_param_drift.cpp)
  target_link_libraries(mapping_test_param_drift trolley_mapping_core GTest::gtest_main)
  target_compile_definitions(mapping_test_param_drift PRIVATE TROLLEY_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../config")
  # The mapping scenario (short populated-hall drive) through the core, against the true map (~1 min).
  catkin_add_gtest(mapping_test_mapping_scenario test/unit/test_mapping_scenario.cpp TIMEOUT 600)
  target_link_libraries(mapping_test_mapping_scenario trolley_mapping_drive ${MAPPING_MAP_LOADER} GTest::gtest_main)
  target_compile_definitions(mapping_test_mapping_scenario PRIVATE
    TROLLEY_MAPPING_MAPS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../maps"
    TROLLEY_MAPPING_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../config/scenarios")
  # build_map on bad bags (runs the tool).
  catkin_add_gtest(mapping_test_build_map_input test/tools/test_build_map_input.cpp)
  target_include_directories(mapping_test_build_map_input PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(mapping_test_build_map_input ${catkin_LIBRARIES} GTest::gtest_main)
  target_compile_definitions(mapping_test_build_map_input PRIVATE BUILD_MAP_BIN="$<TARGET_FILE:build_map>")
  add_dependencies(mapping_test_build_map_input build_map)
endif()
