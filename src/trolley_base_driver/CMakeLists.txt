cmake_minimum_required(VERSION 3.10)
project(trolley_base_driver)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra -Werror)

# libFuzzer target: only with clang (gcc has no -fsanitize=fuzzer).
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  option(TROLLEY_BASE_DRIVER_FUZZ "Build the libFuzzer target for the frame/gateway decoders" ON)
else()
  option(TROLLEY_BASE_DRIVER_FUZZ "Build the libFuzzer target for the frame/gateway decoders" OFF)
endif()

find_package(catkin REQUIRED COMPONENTS
  roscpp nodelet pluginlib tf2_ros diagnostic_updater geometry_msgs nav_msgs sensor_msgs std_msgs std_srvs
  trolley_common)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES trolley_base_driver_core trolley_base_driver_nodelet
  CATKIN_DEPENDS roscpp nodelet pluginlib tf2_ros diagnostic_updater geometry_msgs nav_msgs sensor_msgs std_msgs
                 std_srvs trolley_common)

# ---- core: std + POSIX sockets only, no ROS include paths, no catkin libraries
add_library(trolley_base_driver_core
  src/can_frame.cpp
  src/loopback_transport.cpp
  src/socket_transports.cpp
  src/canopen.cpp
  src/cia402.cpp
  src/kinematics.cpp
  src/bus_link.cpp
  src/power_supervisor.cpp
  src/base_driver_params.cpp
  src/drive_channel.cpp
  src/base_driver.cpp
  src/emulated_drive_od.cpp
  src/emulated_drive.cpp
  src/drive_emulator.cpp
  src/fault_injection.cpp)
target_include_directories(trolley_base_driver_core PUBLIC include ${CMAKE_CURRENT_SOURCE_DIR}/../trolley_common/include)
set_target_properties(trolley_base_driver_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
find_package(Threads REQUIRED)
target_link_libraries(trolley_base_driver_core Threads::Threads)

# ---- nodelets (adapters only)
add_library(trolley_base_driver_nodelet
  src/nodelets/base_driver_nodelet.cpp
  src/nodelets/drive_emulator_nodelet.cpp
  src/nodelets/ros_params.cpp)
target_include_directories(trolley_base_driver_nodelet PRIVATE include ${catkin_INCLUDE_DIRS})
target_link_libraries(trolley_base_driver_nodelet trolley_base_driver_core ${catkin_LIBRARIES})

# ---- benchmark (last stdout line = one JSON object; listed in bench.txt)
add_executable(base_driver_bench bench/base_driver_bench.cpp)
target_link_libraries(base_driver_bench trolley_base_driver_core)

install(TARGETS trolley_base_driver_core trolley_base_driver_nodelet base_driver_bench
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml bench.txt DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(TROLLEY_BASE_DRIVER_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TROLLEY_BASE_DRIVER_FUZZ needs clang (libFuzzer); configure with CMAKE_CXX_COMPILER=clang++")
  endif()
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_FLAGS "-fsanitize=fuzzer")
  set(CMAKE_REQUIRED_LINK_OPTIONS "-fsanitize=fuzzer")
  check_cxx_source_compiles("#include <cstdint>
#include <cstddef>
extern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }" TROLLEY_HAVE_LIBFUZZER)
  unset(CMAKE_REQUIRED_FLAGS)
  unset(CMAKE_REQUIRED_LINK_OPTIONS)
endif()
if(TROLLEY_BASE_DRIVER_FUZZ AND NOT TROLLEY_HAVE_LIBFUZZER)
  message(WARNING "clang cannot link -fsanitize=fuzzer (Debian: install libclang-rt-14-dev); fuzz_decoders not built")
elseif(TROLLEY_BASE_DRIVER_FUZZ)
  add_executable(fuzz_decoders test/fuzz/fuzz_decoders.cpp)
  target_compile_options(fuzz_decoders PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_decoders PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_decoders trolley_base_driver_core)
endif()

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  set(unit_tests can_frame transports canopen cia402 kinematics driver_scripted driver_supervision driver_emulator socketcan fuzz_corpus
                 master_supervision fault_injection power_supervisor bus_link)
  foreach(t ${unit_tests})
    catkin_add_gtest(test_${t} test/unit/test_${t}.cpp)
    target_link_libraries(test_${t} trolley_base_driver_core GTest::gtest_main)
  endforeach()
  # the nodelets' typed parameter conversions (XmlRpc values, no master)
  catkin_add_gtest(test_ros_params test/ros/test_ros_params.cpp)
  target_include_directories(test_ros_params PRIVATE include ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_ros_params trolley_base_driver_nodelet ${catkin_LIBRARIES} GTest::gtest_main)

  target_compile_definitions(test_fuzz_corpus PRIVATE
    FUZZ_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/test/fuzz/corpus")

  # rostest: the driver nodelet against the emulator nodelet over UDP on loopback, sim time
  add_executable(odom_accuracy_test_node EXCLUDE_FROM_ALL test/nodes/odom_accuracy_test_node.cpp)
  target_include_directories(odom_accuracy_test_node PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(odom_accuracy_test_node ${catkin_LIBRARIES} GTest::gtest)
  add_dependencies(tests odom_accuracy_test_node)
  add_rostest(test/driver_emulator_udp.test DEPENDENCIES odom_accuracy_test_node)
  add_executable(bad_params_test_node EXCLUDE_FROM_ALL test/nodes/bad_params_test_node.cpp)
  target_include_directories(bad_params_test_node PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(bad_params_test_node ${catkin_LIBRARIES} GTest::gtest)
  add_dependencies(tests bad_params_test_node)
  add_rostest(test/bad_params.test DEPENDENCIES bad_params_test_node trolley_base_driver_nodelet)
endif()
