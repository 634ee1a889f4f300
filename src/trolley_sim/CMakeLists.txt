cmake_minimum_required(VERSION 3.10)
project(trolley_sim)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra -Werror)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(catkin REQUIRED COMPONENTS
  roscpp nodelet pluginlib rosgraph_msgs geometry_msgs nav_msgs sensor_msgs visualization_msgs
  tf2 tf2_ros tf2_geometry_msgs diagnostic_updater trolley_msgs trolley_common trolley_map_server)
find_package(yaml-cpp REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES trolley_sim_core trolley_sim_nodelet
  CATKIN_DEPENDS roscpp nodelet pluginlib rosgraph_msgs geometry_msgs nav_msgs sensor_msgs
                 visualization_msgs tf2 tf2_ros tf2_geometry_msgs diagnostic_updater trolley_msgs
                 trolley_common trolley_map_server)

# The map loader's core (no ROS) of trolley_map_server: its target in a single-project build,
# else the exported library.
if(TARGET trolley_map_server_core)
  set(TROLLEY_SIM_MAP_LOADER trolley_map_server_core)
else()
  set(TROLLEY_SIM_MAP_LOADER ${trolley_map_server_LIBRARIES})
endif()
set(TROLLEY_SIM_MAP_LOADER_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/../trolley_map_server/include ${trolley_map_server_INCLUDE_DIRS})

# Core: plain C++ (trolley_common's ROS-free headers, yaml-cpp and the map loader's core), no ROS
# include paths.
add_library(trolley_sim_core
  src/core/world.cpp src/core/people.cpp src/core/lidar.cpp src/core/scenario.cpp src/core/simulator.cpp
  src/core/setup.cpp src/core/pacing.cpp src/core/simulator_checks.cpp src/core/sim_params.cpp src/core/objects.cpp)
target_include_directories(trolley_sim_core PUBLIC include ${CMAKE_CURRENT_SOURCE_DIR}/../trolley_common/include)
target_include_directories(trolley_sim_core PRIVATE ${TROLLEY_SIM_MAP_LOADER_INCLUDE})
target_link_libraries(trolley_sim_core yaml-cpp ${TROLLEY_SIM_MAP_LOADER})

# Nodelet: adapts the core to ROS.
add_library(trolley_sim_nodelet src/nodelet/sim_nodelet.cpp src/nodelet/sim_loop.cpp src/nodelet/sim_conversions.cpp)
target_include_directories(trolley_sim_nodelet PRIVATE include ${catkin_INCLUDE_DIRS})
target_link_libraries(trolley_sim_nodelet trolley_sim_core ${TROLLEY_SIM_MAP_LOADER} ${catkin_LIBRARIES})
add_dependencies(trolley_sim_nodelet ${catkin_EXPORTED_TARGETS})

# Benchmark (core only).
add_executable(sim_bench src/bench/sim_bench.cpp)
target_include_directories(sim_bench PRIVATE ${TROLLEY_SIM_MAP_LOADER_INCLUDE})
target_link_libraries(sim_bench trolley_sim_core ${TROLLEY_SIM_MAP_LOADER})
target_compile_definitions(sim_bench PRIVATE TROLLEY_SIM_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

install(TARGETS trolley_sim_core trolley_sim_nodelet sim_bench
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml bench.txt DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  foreach(t test_kinematics test_lidar test_people test_events test_scenario test_faults test_watchdogs test_setup test_drive_lockstep test_pacing test_objects)
    catkin_add_gtest(sim_${t} test/unit/${t}.cpp)
    target_link_libraries(sim_${t} trolley_sim_core GTest::gtest_main)
  endforeach()
  foreach(t sim_test_scenario sim_test_people sim_test_setup)  # these load the project's files
    target_compile_definitions(${t} PRIVATE
      TROLLEY_SIM_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../config/scenarios"
      TROLLEY_SIM_MAPS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../maps"
      TROLLEY_SIM_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/test/data"
      TROLLEY_SIM_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../config")
    target_include_directories(${t} PRIVATE ${TROLLEY_SIM_MAP_LOADER_INCLUDE})
    target_link_libraries(${t} ${TROLLEY_SIM_MAP_LOADER})
  endforeach()
  find_package(rostest REQUIRED)
  add_rostest_gtest(test_sim_direct test/sim_direct.test test/sim_direct_check.cpp)
  add_rostest(test/sim_driver.test DEPENDENCIES test_sim_direct)
  target_include_directories(test_sim_direct PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_sim_direct ${catkin_LIBRARIES} GTest::gtest)
  add_dependencies(test_sim_direct ${catkin_EXPORTED_TARGETS})
  add_rostest_gtest(test_sim_startup test/sim_startup.test test/sim_startup_check.cpp)
  target_include_directories(test_sim_startup PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_sim_startup ${catkin_LIBRARIES} GTest::gtest)
  add_dependencies(test_sim_startup ${catkin_EXPORTED_TARGETS})
  add_rostest_gtest(test_sim_map_check test/sim_map_mismatch.test test/sim_map_check.cpp)
  add_rostest(test/sim_map_match.test DEPENDENCIES test_sim_map_check)
  target_include_directories(test_sim_map_check PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_sim_map_check ${catkin_LIBRARIES} GTest::gtest)
  add_dependencies(test_sim_map_check ${catkin_EXPORTED_TARGETS})
  add_rostest_gtest(test_sim_lockstep test/sim_lockstep.test test/sim_lockstep_check.cpp)
  target_include_directories(test_sim_lockstep PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_sim_lockstep ${catkin_LIBRARIES} GTest::gtest)
  add_dependencies(test_sim_lockstep ${catkin_EXPORTED_TARGETS})
endif()
