cmake_minimum_required(VERSION 3.10)
project(trolley_bringup)
find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()
catkin_install_python(PROGRAMS scripts/metrics_recorder scripts/make_report scripts/stack_bench test/check_deps.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
if(CATKIN_ENABLE_TESTING)
  # Every package.xml dependency must be installed by scripts/install-deps.
  catkin_run_tests_target(check deps check_deps.xml
    COMMAND "/usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/check_deps.py --root ${PROJECT_SOURCE_DIR}/../.. --xml ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/check_deps.xml")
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
