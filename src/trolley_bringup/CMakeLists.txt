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
endif()
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # The paper's experiments end to end (headless, sim time, lock-step at 3x) and rviz under Xvfb.
  add_rostest(test/tracking.test)
  add_rostest(test/populated_hall.test)
  # Not in the default set (catkin_make --source . -DTROLLEY_EXTRA_E2E=ON run_tests): the narrow space
  # passed 5 of 6 runs at 3x with the final settings (the turning-in-place cost), 4 of 5 before it,
  # and at 5x requested 2 of 2 runs detached (one during a build); the airport passed 3 of 3 earlier.
  # Too few clean runs yet for a test that gates CI (see src/trolley_nmpc/README.md).
  option(TROLLEY_EXTRA_E2E "also run the narrow-space and airport transports end to end" OFF)
  if(TROLLEY_EXTRA_E2E)
    add_rostest(test/narrow_space.test)
    add_rostest(test/airport.test)
  endif()
  add_rostest(test/rviz_screenshot.test)
endif()
