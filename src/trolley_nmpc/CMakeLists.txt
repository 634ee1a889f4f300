cmake_minimum_required(VERSION 3.10)
project(trolley_nmpc)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra -Werror)

find_package(catkin REQUIRED COMPONENTS
  roscpp nodelet pluginlib dynamic_reconfigure diagnostic_updater geometry_msgs nav_msgs
  diagnostic_msgs tf2 tf2_geometry_msgs trolley_msgs trolley_common)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

generate_dynamic_reconfigure_options(cfg/Nmpc.cfg)

# The core's headers include Ipopt's (nmpc_tnlp.h, nmpc_solver.h): DEPENDS IPOPT exports its include
# directory and library (pkg_check_modules sets IPOPT_INCLUDE_DIRS, IPOPT_LIBRARIES) to every consumer.
catkin_package(
  INCLUDE_DIRS include
  LIBRARIES trolley_nmpc_core trolley_nmpc_nodelet
  CATKIN_DEPENDS roscpp nodelet pluginlib dynamic_reconfigure diagnostic_updater geometry_msgs nav_msgs
    diagnostic_msgs tf2 tf2_geometry_msgs trolley_msgs trolley_common
  DEPENDS IPOPT)

# Core: plain C++ + Ipopt, no ROS include, no catkin library (trolley_common is header-only here).
add_library(trolley_nmpc_core
  src/nmpc_params.cpp
  src/nmpc_param_table.cpp
  src/reference_path.cpp
  src/nmpc_tnlp.cpp
  src/nmpc_tnlp_hessian.cpp
  src/people.cpp
  src/nmpc_solver.cpp
  src/mumps_analysis_cache.cpp
  src/ipopt_process_clock.cpp
  src/heap_retention.cpp
  src/corridor.cpp
  src/nmpc_controller.cpp
  src/cycle_supervisor.cpp
  src/closed_loop.cpp)
target_include_directories(trolley_nmpc_core PUBLIC include ${trolley_common_INCLUDE_DIRS})
target_link_libraries(trolley_nmpc_core PUBLIC PkgConfig::IPOPT PRIVATE ${CMAKE_DL_LIBS})

# Nodelets: adapt messages, parameters and time only.
add_library(trolley_nmpc_nodelet src/nmpc_nodelet.cpp src/tracking_path_publisher_nodelet.cpp)
target_include_directories(trolley_nmpc_nodelet PRIVATE include ${catkin_INCLUDE_DIRS})
target_link_libraries(trolley_nmpc_nodelet trolley_nmpc_core ${catkin_LIBRARIES})
add_dependencies(trolley_nmpc_nodelet ${PROJECT_NAME}_gencfg ${catkin_EXPORTED_TARGETS})

add_executable(nmpc_bench src/nmpc_bench.cpp)
target_link_libraries(nmpc_bench trolley_nmpc_core)

install(TARGETS trolley_nmpc_core trolley_nmpc_nodelet nmpc_bench
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml bench.txt DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  foreach(t test_latency_compensation test_reference_path test_derivatives test_derivative_checker test_closed_loop
           test_failures test_people test_people_walls test_bearing_limit test_supervisor test_linear_solver test_cycle_report
           test_event_stop)
    catkin_add_gtest(${t} test/unit/${t}.cpp)
    target_link_libraries(${t} trolley_nmpc_core GTest::gtest_main)
  endforeach()
  # Tables vs cfg/Nmpc.cfg (the generated NmpcConfig) and config/nmpc.yaml.
  find_package(yaml-cpp REQUIRED)
  # Regression runs of the soak on the real maps with the deployed configuration.
  find_package(trolley_map_server REQUIRED)
  catkin_add_gtest(test_soak_regressions test/unit/test_soak_regressions.cpp)
  target_include_directories(test_soak_regressions PRIVATE ${trolley_map_server_INCLUDE_DIRS} ${YAML_CPP_INCLUDE_DIR})
  target_compile_definitions(test_soak_regressions PRIVATE TROLLEY_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../config"
                             TROLLEY_MAPS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../maps")
  target_link_libraries(test_soak_regressions trolley_nmpc_core ${trolley_map_server_LIBRARIES} ${YAML_CPP_LIBRARIES}
                        GTest::gtest_main)
  catkin_add_gtest(test_nmpc_param_drift test/unit/test_param_drift.cpp)
  target_include_directories(test_nmpc_param_drift PRIVATE include ${catkin_INCLUDE_DIRS} ${CATKIN_DEVEL_PREFIX}/include
                             ${YAML_CPP_INCLUDE_DIR})
  target_compile_definitions(test_nmpc_param_drift PRIVATE TROLLEY_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../config")
  target_link_libraries(test_nmpc_param_drift trolley_nmpc_core ${catkin_LIBRARIES} ${YAML_CPP_LIBRARIES} GTest::gtest_main)
  add_dependencies(test_nmpc_param_drift ${PROJECT_NAME}_gencfg)
  find_package(rostest REQUIRED)
  add_rostest_gtest(test_nmpc_nodelet test/nmpc_nodelet.test test/nmpc_nodelet_test.cpp)
  target_include_directories(test_nmpc_nodelet PRIVATE include ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_nmpc_nodelet trolley_nmpc_core ${catkin_LIBRARIES} GTest::gtest)
  add_rostest(test/bad_params.test)
endif()
