cmake_minimum_required(VERSION 3.10)
project(trolley_localization)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra -Werror)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(catkin REQUIRED COMPONENTS trolley_common)
find_package(Eigen3 REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES trolley_localization_core
  CATKIN_DEPENDS trolley_common
  DEPENDS EIGEN3)

# Core: plain C++ + Eigen + trolley_common's ROS-free headers; no ROS include paths.
# The scan matcher (scan2d, distance_field, scan_matcher) is shared with trolley_mapping.
add_library(trolley_localization_core src/scan2d.cpp src/distance_field.cpp src/scan_matcher.cpp)
target_include_directories(trolley_localization_core PUBLIC include ${EIGEN3_INCLUDE_DIRS}
  ${CMAKE_CURRENT_SOURCE_DIR}/../trolley_common/include)

install(TARGETS trolley_localization_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  foreach(t scan2d distance_field scan_matcher)
    catkin_add_gtest(loc_test_${t} test/unit/test_${t}.cpp)
    target_include_directories(loc_test_${t} PRIVATE test/unit)
    target_link_libraries(loc_test_${t} trolley_localization_core GTest::gtest_main)
  endforeach()
endif()
