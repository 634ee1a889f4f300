cmake_minimum_required(VERSION 3.10)
project(trolley_hybrid_astar)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra -Werror)

find_package(catkin REQUIRED COMPONENTS roscpp nodelet pluginlib actionlib actionlib_msgs nav_msgs
  geometry_msgs diagnostic_updater tf2 trolley_msgs trolley_common trolley_map_server)
find_package(ompl REQUIRED)
find_package(yaml-cpp REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_core ${PROJECT_NAME}_nodelet
  CATKIN_DEPENDS roscpp nodelet pluginlib actionlib actionlib_msgs nav_msgs geometry_msgs
    diagnostic_updater tf2 trolley_msgs trolley_common
  DEPENDS OMPL)

# trolley_common's core headers (assembly.h, grid.h) without any ROS include path.
find_path(TROLLEY_COMMON_CORE_INCLUDE trolley_common/assembly.h
  HINTS ${trolley_common_INCLUDE_DIRS} ${CMAKE_CURRENT_SOURCE_DIR}/../trolley_common/include NO_DEFAULT_PATH)

# ---- core library: no ROS include, no catkin library ----
add_library(${PROJECT_NAME}_core
  src/footprint.cpp
  src/collision_checker.cpp
  src/assembly_state_space.cpp
  src/hybrid_astar.cpp
  src/dubins_guard.cpp
  src/dijkstra_heuristic.cpp
  src/path_postprocess.cpp
  src/curvature_blend.cpp
  src/path_validator.cpp
  src/planner_core.cpp
  src/transport_goal.cpp
  src/transport_monitor.cpp
  src/state_outage.cpp
  src/replan.cpp
  src/replan_supervisor.cpp
  src/param_table.cpp)
target_include_directories(${PROJECT_NAME}_core PUBLIC include ${TROLLEY_COMMON_CORE_INCLUDE})
target_include_directories(${PROJECT_NAME}_core SYSTEM PUBLIC ${OMPL_INCLUDE_DIRS})
target_link_libraries(${PROJECT_NAME}_core PUBLIC ${OMPL_LIBRARIES})

# ---- nodelet: adapts only ----
add_library(${PROJECT_NAME}_nodelet src/planner_nodelet.cpp src/ros_planner.cpp)
target_include_directories(${PROJECT_NAME}_nodelet PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(${PROJECT_NAME}_nodelet ${PROJECT_NAME}_core ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME}_nodelet ${catkin_EXPORTED_TARGETS})

# ---- benchmark ----
add_executable(planner_bench src/planner_bench.cpp)
target_compile_definitions(planner_bench PRIVATE
  TROLLEY_MAPS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../maps"
  TROLLEY_BENCH_CASES="${CMAKE_CURRENT_SOURCE_DIR}/config/bench_cases.yaml"
  TROLLEY_BENCH_REVERSE_CASES="${CMAKE_CURRENT_SOURCE_DIR}/config/bench_cases_reverse.yaml")
target_include_directories(planner_bench PRIVATE ${trolley_map_server_INCLUDE_DIRS})
target_link_libraries(planner_bench ${PROJECT_NAME}_core ${trolley_map_server_LIBRARIES} ${YAML_CPP_LIBRARIES})

install(TARGETS ${PROJECT_NAME}_core ${PROJECT_NAME}_nodelet planner_bench
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES nodelet_plugins.xml bench.txt DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_state_space test/unit/test_state_space.cpp)
  target_link_libraries(test_state_space ${PROJECT_NAME}_core GTest::gtest_main)
  catkin_add_gtest(test_collision test/unit/test_collision.cpp)
  target_link_libraries(test_collision ${PROJECT_NAME}_core GTest::gtest_main)
  catkin_add_gtest(test_curvature_blend test/unit/test_curvature_blend.cpp)
  target_link_libraries(test_curvature_blend ${PROJECT_NAME}_core GTest::gtest_main)
  catkin_add_gtest(test_hybrid_astar test/unit/test_hybrid_astar.cpp)
  target_link_libraries(test_hybrid_astar ${PROJECT_NAME}_core GTest::gtest_main)
  catkin_add_gtest(test_reverse test/unit/test_reverse.cpp)
  target_link_libraries(test_reverse ${PROJECT_NAME}_core GTest::gtest_main)
  catkin_add_gtest(test_headings test/unit/test_headings.cpp)
  target_link_libraries(test_headings ${PROJECT_NAME}_core GTest::gtest_main)
  catkin_add_gtest(test_goal_validation test/unit/test_goal_validation.cpp)
  target_link_libraries(test_goal_validation ${PROJECT_NAME}_core GTest::gtest_main)
  catkin_add_gtest(test_transport_monitor test/unit/test_transport_monitor.cpp)
  target_link_libraries(test_transport_monitor ${PROJECT_NAME}_core GTest::gtest_main)
  catkin_add_gtest(test_state_outage test/unit/test_state_outage.cpp)
  target_link_libraries(test_state_outage ${PROJECT_NAME}_core GTest::gtest_main)
  catkin_add_gtest(test_replan test/unit/test_replan.cpp)
  target_compile_definitions(test_replan PRIVATE
    TROLLEY_PLANNER_YAML="${CMAKE_CURRENT_SOURCE_DIR}/../../config/planner.yaml")
  target_link_libraries(test_replan ${PROJECT_NAME}_core ${YAML_CPP_LIBRARIES} GTest::gtest_main)
  # target named after the package: trolley_common has a test_param_table of its own
  catkin_add_gtest(test_planner_param_table test/unit/test_param_table.cpp)
  target_compile_definitions(test_planner_param_table PRIVATE
    TROLLEY_PLANNER_YAML="${CMAKE_CURRENT_SOURCE_DIR}/../../config/planner.yaml")
  target_link_libraries(test_planner_param_table ${PROJECT_NAME}_core ${YAML_CPP_LIBRARIES} GTest::gtest_main)
  catkin_add_gtest(test_maps_validator test/unit/test_maps_validator.cpp)
  target_compile_definitions(test_maps_validator PRIVATE
    TROLLEY_MAPS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../maps"
    TROLLEY_BENCH_CASES="${CMAKE_CURRENT_SOURCE_DIR}/config/bench_cases.yaml")
  target_include_directories(test_maps_validator PRIVATE ${trolley_map_server_INCLUDE_DIRS})
  target_link_libraries(test_maps_validator ${PROJECT_NAME}_core ${trolley_map_server_LIBRARIES}
    ${YAML_CPP_LIBRARIES} GTest::gtest_main)

  find_package(rostest REQUIRED)
  add_rostest_gtest(test_planner_ros test/planner.test test/planner_ros_test.cpp)
  target_include_directories(test_planner_ros PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_planner_ros ${catkin_LIBRARIES} GTest::gtest)
  add_dependencies(test_planner_ros ${catkin_EXPORTED_TARGETS})
  add_rostest(test/planner_nomap.test DEPENDENCIES test_planner_ros)
  add_rostest_gtest(test_planner_replan test/planner_replan.test test/planner_replan_test.cpp)
  target_include_directories(test_planner_replan PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_planner_replan ${catkin_LIBRARIES} GTest::gtest)
  add_dependencies(test_planner_replan ${catkin_EXPORTED_TARGETS})
endif()
