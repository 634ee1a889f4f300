cmake_minimum_required(VERSION 3.10)
project(trolley_map_server)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra -Werror)

find_package(catkin REQUIRED COMPONENTS trolley_common roscpp nodelet pluginlib nav_msgs)
find_package(yaml-cpp REQUIRED)

# Only the core library is exported: consumers' core libraries link it without ROS. Its header
# (map_loader.h) includes trolley_common/grid.h, so trolley_common is exported with it.
catkin_package(INCLUDE_DIRS include LIBRARIES trolley_map_server_core CATKIN_DEPENDS trolley_common)

# Core: yaml-cpp + std, no ROS include path and no catkin library.
add_library(trolley_map_server_core src/map_loader.cpp)
target_include_directories(trolley_map_server_core PUBLIC include ${trolley_common_INCLUDE_DIRS})
target_link_libraries(trolley_map_server_core PRIVATE ${YAML_CPP_LIBRARIES})
set_target_properties(trolley_map_server_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Nodelet: adapts only.
add_library(trolley_map_server_nodelet src/map_server_nodelet.cpp)
target_include_directories(trolley_map_server_nodelet PRIVATE include ${catkin_INCLUDE_DIRS})
target_link_libraries(trolley_map_server_nodelet trolley_map_server_core ${catkin_LIBRARIES})
add_dependencies(trolley_map_server_nodelet ${catkin_EXPORTED_TARGETS})

# Benchmark (make bench, bench.txt): load time of every workspace map.
add_executable(map_loader_bench src/map_loader_bench.cpp)
target_compile_definitions(map_loader_bench PRIVATE TROLLEY_MAPS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../maps")
target_link_libraries(map_loader_bench trolley_map_server_core)

install(TARGETS trolley_map_server_core trolley_map_server_nodelet map_loader_bench
        ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml bench.txt DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_map_loader test/unit/test_map_loader.cpp
                   WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_map_loader PRIVATE
                             TROLLEY_MAPS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../maps")
  target_link_libraries(test_map_loader trolley_map_server_core GTest::gtest_main)

  catkin_add_gtest(test_map_server_settings test/unit/test_map_server_settings.cpp)
  target_link_libraries(test_map_server_settings trolley_map_server_core GTest::gtest_main)
  find_package(rostest REQUIRED)
  add_rostest_gtest(test_map_server_ros test/map_server.test test/map_server_ros_test.cpp)
  target_include_directories(test_map_server_ros PRIVATE include ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_map_server_ros trolley_map_server_core ${catkin_LIBRARIES} GTest::gtest)
endif()
