# Entry points of the workspace (see README.md):
#   make demo    install what is missing, build, run the narrow-space transport, print the report
#   make test    install what is missing, build, run every gtest and rostest, print a summary
#   make bench   install what is missing, build, run every package's benchmark -> results/bench/
#   make soak    install what is missing, build, run the randomized soak and fault campaign -> results/soak/
#                (SOAK_RUNS, default 25, about 30 min; SOAK_SEED, default 1)
#   make two-machine  (root) leader, follower and world computers in network namespaces: link drops and a
#                follower reboot -> results/two_machine/ (TWO_MACHINE_FAULTS, default all five)
#   make map-from-sim  mapping drives in the simulator, maps built and compared with the true maps (~10 min)
#   make colcon  the same packages built by colcon into build_colcon/ and install_colcon/
#   make format-check  C++ files against .clang-format (FORMAT_BASE=REV: only lines changed since REV)
# Variables: JOBS (parallel build jobs, default 2), SCENARIO (demo scenario), RVIZ=1 (demo with rviz).
SHELL := /bin/bash
JOBS ?= 2
SCENARIO ?= narrow_space
RVIZ ?= 0
export PATH := /usr/bin:/bin:/usr/sbin:/sbin:$(PATH)
CATKIN_MAKE := catkin_make --source . -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCMAKE_BUILD_TYPE=Release

.PHONY: deps build test demo bench colcon clean

deps:
	@scripts/install-deps

build: deps
	$(CATKIN_MAKE) -j$(JOBS)

test: build
	@scripts/run-tests -j$(JOBS)

demo: build
	@scripts/demo $(SCENARIO) $(if $(filter 1,$(RVIZ)),--rviz,)

bench: build
	@scripts/bench

# colcon has its own build and install bases, so that it and catkin_make (build/, devel/) coexist;
# source install_colcon/setup.bash to use its install space. One package at a time, JOBS compilers.
COLCON_BUILD ?= build_colcon
COLCON_INSTALL ?= install_colcon
colcon: deps
	MAKEFLAGS=-j$(JOBS) colcon build --base-paths src --build-base $(COLCON_BUILD) --install-base $(COLCON_INSTALL) \
	  --parallel-workers 1 --cmake-args -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCMAKE_BUILD_TYPE=Release

clean:
	rm -rf build devel install log $(COLCON_BUILD) $(COLCON_INSTALL)

# make format-check: every C++ file under src/ against .clang-format (make test runs the same check, one
# JUnit case per package); FORMAT_BASE=REV checks only the lines changed since REV (e.g. main).
FORMAT_BASE ?=
.PHONY: format-check
format-check:
	@scripts/check-format $(if $(FORMAT_BASE),--base $(FORMAT_BASE),)

# make soak: the randomized soak and fault campaign (scripts/soak, config/soak.yaml) -> results/soak/summary.json.
# SOAK_RUNS (default 25: about 30 min here, 58 s per run measured; SOAK_RUNS=200 for the full campaign), SOAK_SEED (master seed),
# SOAK_PROFILE (named overrides in config/soak.yaml, e.g. campaign: lock-step at up to 3x).
SOAK_RUNS ?= 25
SOAK_SEED ?= 1
SOAK_PROFILE ?=
.PHONY: soak
soak: build
	@scripts/soak --runs $(SOAK_RUNS) --seed $(SOAK_SEED) $(if $(SOAK_PROFILE),--profile $(SOAK_PROFILE),)

# make two-machine: the two-machine test bed (scripts/two-machine, needs root): leader, follower and the simulated
# world in network namespaces; the transport over the robots' link, then the link down 0.3 / 1 / 5 s and a follower
# reboot mid-transport -> results/two_machine/<fault>.json, summary.json. TWO_MACHINE_FAULTS picks the runs.
TWO_MACHINE_FAULTS ?= none,link_0.3,link_1,link_5,reboot
.PHONY: two-machine
two-machine: build
	@scripts/two-machine --faults $(TWO_MACHINE_FAULTS)

# make map-from-sim: the long mapping check (scripts/map-from-sim): simulated mapping drives with people in the
# populated hall and the airport terminal, maps built and compared with the true maps (about 10 min).
.PHONY: map-from-sim
map-from-sim: build
	@scripts/map-from-sim populated_hall && scripts/map-from-sim airport_terminal
