cmake_minimum_required(VERSION 3.10)
project(trolley_fsa)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra -Werror)

find_package(catkin REQUIRED COMPONENTS roscpp nodelet pluginlib dynamic_reconfigure diagnostic_updater
  actionlib_msgs visualization_msgs geometry_msgs nav_msgs trolley_msgs trolley_common)

generate_dynamic_reconfigure_options(cfg/Fsa.cfg)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES trolley_fsa_core trolley_fsa_nodelet
  CATKIN_DEPENDS roscpp nodelet pluginlib dynamic_reconfigure diagnostic_updater actionlib_msgs
    visualization_msgs geometry_msgs nav_msgs trolley_msgs trolley_common)

# Core: plain C++ plus trolley_common's header-only assembly geometry; no ROS include path, no catkin library.
add_library(trolley_fsa_core src/behavior_selector.cpp src/passing.cpp src/path_front.cpp src/protective_fields.cpp src/selector_params.cpp
  src/selector_support.cpp)
target_include_directories(trolley_fsa_core PUBLIC include ${trolley_common_INCLUDE_DIRS})

# Nodelet: adapts messages, parameters and time.
add_library(trolley_fsa_nodelet src/fsa_nodelet.cpp)
target_include_directories(trolley_fsa_nodelet PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(trolley_fsa_nodelet trolley_fsa_core ${catkin_LIBRARIES})
add_dependencies(trolley_fsa_nodelet ${PROJECT_NAME}_gencfg ${catkin_EXPORTED_TARGETS})

install(TARGETS trolley_fsa_core trolley_fsa_nodelet
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_behavior_selector test/unit/test_behavior_selector.cpp)
  target_link_libraries(test_behavior_selector trolley_fsa_core GTest::gtest_main)
  catkin_add_gtest(test_fsa_inching test/unit/test_inching.cpp)
  target_link_libraries(test_fsa_inching trolley_fsa_core GTest::gtest_main)
  catkin_add_gtest(test_fsa_reverse test/unit/test_reverse.cpp)
  target_link_libraries(test_fsa_reverse trolley_fsa_core GTest::gtest_main)
  catkin_add_gtest(test_fields test/unit/test_fields.cpp)
  target_link_libraries(test_fields trolley_fsa_core GTest::gtest_main)
  catkin_add_gtest(test_protective_fields test/unit/test_protective_fields.cpp)
  target_link_libraries(test_protective_fields trolley_fsa_core GTest::gtest_main)

  catkin_add_gtest(test_path_front test/unit/test_path_front.cpp)
  target_link_libraries(test_path_front trolley_fsa_core GTest::gtest_main)
  catkin_add_gtest(test_passing test/unit/test_passing.cpp)
  target_compile_definitions(test_passing PRIVATE TROLLEY_MAPS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../maps")
  target_link_libraries(test_passing trolley_fsa_core GTest::gtest_main)
  # Tables vs cfg/Fsa.cfg (the generated FsaConfig) and config/fsa.yaml (issue 18).
  find_package(yaml-cpp REQUIRED)
  catkin_add_gtest(test_fsa_param_drift test/unit/test_param_drift.cpp)
  target_include_directories(test_fsa_param_drift PRIVATE include ${catkin_INCLUDE_DIRS}
                             ${CATKIN_DEVEL_PREFIX}/include ${YAML_CPP_INCLUDE_DIR})
  target_compile_definitions(test_fsa_param_drift PRIVATE TROLLEY_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../config")
  target_link_libraries(test_fsa_param_drift trolley_fsa_core ${catkin_LIBRARIES} ${YAML_CPP_LIBRARIES}
                        GTest::gtest_main)
  add_dependencies(test_fsa_param_drift ${PROJECT_NAME}_gencfg)

  find_package(rostest REQUIRED)
  add_rostest_gtest(test_fsa_node test/fsa.test test/fsa_node_test.cpp)
  target_include_directories(test_fsa_node PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_fsa_node ${catkin_LIBRARIES} GTest::gtest)
  add_dependencies(test_fsa_node ${catkin_EXPORTED_TARGETS})
  add_rostest_gtest(test_fsa_bad_params test/fsa_bad_params.test test/fsa_bad_params_test.cpp)
  target_include_directories(test_fsa_bad_params PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_fsa_bad_params ${catkin_LIBRARIES} GTest::gtest)
endif()
