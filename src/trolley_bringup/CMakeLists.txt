cmake_minimum_required(VERSION 3.10)
project(trolley_bringup)
find_package(catkin REQUIRED)
catkin_package()
catkin_install_python(PROGRAMS test/check_deps.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
if(CATKIN_ENABLE_TESTING)
  # Every package.xml dependency must be installed by scripts/install-deps.
  catkin_run_tests_target(check deps check_deps.xml
    COMMAND "/usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/check_deps.py --root ${PROJECT_SOURCE_DIR}/../.. --xml ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/check_deps.xml")
endif()
