# Top-level CMake file of the workspace: builds every catkin package under src/ as one CMake
# project, as catkin's toplevel.cmake does. Used by `make build` (catkin_make --source .) and by
#   cmake -S . -B build -DPYTHON_EXECUTABLE=/usr/bin/python3 && cmake --build build -j2
# colcon recognises this file as a catkin toplevel and skips it, building src/* one by one.
cmake_minimum_required(VERSION 3.10)
project(Project)
set(CATKIN_TOPLEVEL TRUE)
set(CATKIN_TOPLEVEL_FIND_PACKAGE TRUE)
find_package(catkin REQUIRED)
unset(CATKIN_TOPLEVEL_FIND_PACKAGE)
catkin_workspace()
