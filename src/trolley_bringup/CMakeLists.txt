cmake_minimum_required(VERSION 3.10)
project(trolley_bringup)
find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()
catkin_install_python(PROGRAMS scripts/metrics_recorder scripts/make_report scripts/stack_bench test/check_deps.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# The install space (README.md, "Installing"). launch/, config/, maps/ and urdf/ stay at the workspace
# root; this package owns them: src/trolley_bringup/{launch,config,maps,urdf} are symlinks to them
# (so `$(find trolley_bringup)/launch/...` and `roslaunch trolley_bringup leader.launch` work in the
# devel space) and they are installed, with the same layout, into this package's share folder, where
# the launch files' `$(dirname)/../config/...` resolve as they do at the workspace root.
# REALPATH: the directories the symlinks point to, so that their files are installed, not the links.
foreach(dir launch config maps urdf)
  get_filename_component(trolley_dir "${CMAKE_CURRENT_SOURCE_DIR}/${dir}" REALPATH)
  if(NOT IS_DIRECTORY "${trolley_dir}")
    message(FATAL_ERROR "trolley_bringup: ${CMAKE_CURRENT_SOURCE_DIR}/${dir} must be a symlink to the workspace's ${dir}/")
  endif()
  install(DIRECTORY "${trolley_dir}/" DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/${dir} USE_SOURCE_PERMISSIONS
    PATTERN "__pycache__" EXCLUDE PATTERN "*.pyc" EXCLUDE)
endforeach()
install(DIRECTORY rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES bench.txt DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# The end-to-end rostests and their checkers, so that an install space can check itself
# (`rostest trolley_bringup tracking.test`; scripts/test-install runs it in CI).
install(FILES test/tracking.test test/narrow_space.test test/populated_hall.test test/airport.test
  test/populated_hall_crowd.test test/blocked_aisle.test test/blocked_aisle_removed.test test/blocked_narrow.test test/dead_end.test
  test/populated_hall_built_map.test test/rviz_screenshot.test DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/test)
catkin_install_python(PROGRAMS test/experiment_test.py test/rviz_screenshot_test.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
if(CATKIN_ENABLE_TESTING)
  # Every package.xml dependency must be installed by scripts/install-deps.
  catkin_run_tests_target(check deps check_deps.xml
    COMMAND "/usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/check_deps.py --root ${PROJECT_SOURCE_DIR}/../.. --xml ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/check_deps.xml")
endif()
if(CATKIN_ENABLE_TESTING)
  # Source checks (scripts/check-sources): no core source includes a ROS header, every included package
  # is declared in package.xml and exported by catkin_package(); one JUnit case per package and check.
  catkin_run_tests_target(check sources check_sources.xml
    COMMAND "/usr/bin/python3 ${PROJECT_SOURCE_DIR}/../../scripts/check-sources --root ${PROJECT_SOURCE_DIR}/../.. --quiet --xml ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/check_sources.xml")
  # C++ layout (scripts/check-format): every source under src/ follows .clang-format; one JUnit case per package.
  catkin_run_tests_target(check format check_format.xml
    COMMAND "${PROJECT_SOURCE_DIR}/../../scripts/check-format --xml ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/check_format.xml")
  # ... and its rules on a fake workspace (each fails on what it names)
  catkin_run_tests_target(pytest check_sources pytest-check_sources.xml
    COMMAND "/usr/bin/python3 -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/test/unit/test_check_sources.py --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-check_sources.xml")
endif()
if(CATKIN_ENABLE_TESTING)
  catkin_run_tests_target(pytest metrics pytest-metrics.xml
    COMMAND "/usr/bin/python3 -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/test/unit/test_metrics.py --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-metrics.xml")
  # The recorder's checks without ROS (assembly input, map check, start-up failures, watchdog) and
  # the person distance to every body.
  catkin_run_tests_target(pytest recorder pytest-recorder.xml
    COMMAND "/usr/bin/python3 -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/test/unit/test_recorder.py --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-recorder.xml")
  # Start-up errors end the launch: sim.launch with a truncated map, trolleys:=0 / -3, a NaN stack
  # length, each run by roslaunch as a subprocess with its own master and a hard timeout (~2-3 min).
  catkin_run_tests_target(pytest startup_failure pytest-startup_failure.xml
    COMMAND "/usr/bin/python3 -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/test/startup_failure_test.py --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-startup_failure.xml")
endif()
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # The paper's experiments end to end (headless, sim time, lock-step at 2x) and rviz under Xvfb.
  add_rostest(test/tracking.test)
  add_rostest(test/populated_hall.test)
  add_rostest(test/narrow_space.test)
  # The long airport transport (about 3 min of wall time at 2x): in the default set since the simulated
  # people queue behind the assembly where they cannot pass it (8 of 8 runs; before, 2 of 7 ended with
  # a pedestrian who squeezed between the leader and a check-in island).
  add_rostest(test/airport.test)
  add_rostest(test/rviz_screenshot.test)
  # Issue 19 (about 1 min of wall time each at 2x): 20 people passed, an unmapped cart replanned
  # around (and removed again), a cart with no way around (BLOCKED), a dead end left in reverse.
  add_rostest(test/populated_hall_crowd.test)
  add_rostest(test/blocked_aisle.test)
  add_rostest(test/blocked_aisle_removed.test)
  add_rostest(test/blocked_narrow.test)
  add_rostest(test/dead_end.test)
  # Issue 16: the populated hall on the map trolley_mapping built from a mapping drive (maps/built/).
  add_rostest(test/populated_hall_built_map.test)
endif()
if(CATKIN_ENABLE_TESTING)
  # The soak (issue 17): its pure-Python parts without ROS, and a small fixed-seed campaign
  # (scripts/soak --profile quick: a few short runs, under 8 min) asserting its summary.json.
  catkin_run_tests_target(pytest soak_unit pytest-soak_unit.xml
    COMMAND "/usr/bin/python3 -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/test/soak_unit_test.py --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-soak_unit.xml")
  catkin_run_tests_target(pytest soak_fixed pytest-soak_fixed.xml
    COMMAND "/usr/bin/python3 -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/test/soak_fixed_test.py --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-soak_fixed.xml")
endif()
if(CATKIN_ENABLE_TESTING)
  # The two-machine test bed (issue 21): its figures without ROS, and one run of scripts/two-machine
  # (leader, follower and world in network namespaces; the robots' link down for 1 s mid-transport;
  # about 2-3 min). Skipped, with the reason, where network namespaces cannot be created (not root).
  catkin_run_tests_target(pytest two_machine_lib pytest-two_machine_lib.xml
    COMMAND "/usr/bin/python3 -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/test/two_machine/test_two_machine_lib.py --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-two_machine_lib.xml")
  catkin_run_tests_target(pytest two_machine pytest-two_machine.xml
    COMMAND "/usr/bin/python3 -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/test/two_machine/two_machine_test.py --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-two_machine.xml")
endif()
