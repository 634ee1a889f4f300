# trolley_sim/SimNodelet (launch/include/sim.launch). Units REP 103 (m, rad, s). The assembly's
# dimensions (l, footprints, wheels, marker, LiDAR mounts) come from /trolley/assembly only.

# --- run ---------------------------------------------------------------------------------------
mode: direct                 # direct: /<robot>/cmd_vel in, /<robot>/odom + tf odom->base_link out
                             # driver: /<robot>/wheels/command in (drive emulator); both modes
                             # publish /<robot>/wheels/state (wheel angles and speeds)
real_time_factor: 1.0        # sim seconds per wall second; 0 = as fast as possible
start_time: 0.0              # /clock at the scenario start [s]
dt: 0.01                     # physics step [s]
clock_rate: 0.0              # /clock messages per sim second; 0 = every step (1 / dt)
lockstep: false              # true: before sim time passes the controller's next cycle, wait (wall time) for
                             # that cycle's message on lockstep_topic (trolley_msgs/NmpcStatus: cycle_time +
                             # period), so the NMPC's solve takes no sim time and any real-time factor is as
                             # valid as 1x; engaged from the first message (launch/sim.launch sets it true);
                             # not engaged (before it, or after a silence) the clock runs at most at real time
lockstep_topic: /trolley/nmpc/status
lockstep_timeout: 1.0        # [s] wall time without a cycle before the simulation runs free (warning)
lockstep_latency: 0.01       # [s] sim time the simulation may run past a cycle's due time while the controller
                             # computes it (its command then takes effect up to this late, like a solve on a robot:
                             # 2-6 ms of Ipopt plus the CAN round trip; the drivers' 50 Hz cycle adds up to 20 ms
                             # anyway). 0 serialises simulation and solve: 4.0-4.9x at 5x requested instead of 5.0x
drive_lockstep: true         # with lockstep, in driver mode: sim time also waits (wall time) for each base
                             # driver's odometry, so it never runs more than drive_lockstep_lag past a live driver:
                             # a starved driver process (2x-5x on a loaded machine) is not taken for a dead master
                             # by the drives' sim-time supervision (0x1016 heartbeat, 0x1400:5 RPDO deadline)
drive_lockstep_lag: 0.1      # [s] of sim time: the drivers' 50 Hz odometry is stamped with the SYNC of a
                             # cycle or two before (0.06 stalled the clock once a minute); well inside the drives'
                             # 0.2-0.25 s supervision
drive_lockstep_timeout: 0.5  # [s] wall time without odometry before a driver is not waited for (killed: the
                             # drives' own supervision acts); waited for again once it catches up

# --- output rates [Hz] (0 = off) ----------------------------------------------------------------
odom_rate: 50.0              # direct mode odometry + tf
wheel_state_rate: 100.0      # /<robot>/wheels/state (both modes)
ground_truth_rate: 50.0      # /sim/ground_truth and tf map->sim/stack
pedestrians_rate: 10.0       # /sim/pedestrians
markers_rate: 10.0           # /sim/markers (only with subscribers)
transform_tolerance: 0.1     # map->odom is stamped this far ahead, as AMCL does [s]
publish_map_odom_tf: true    # tf map-><robot>/odom from the localization, as AMCL would
check_map: true              # compare /map (the map server's) with the scenario's map: ERROR if they differ
built_map: false             # true: /map was built from a drive (trolley_mapping), not the scenario's map: no error
publish_goal: false          # publish the scenario's goal (latched) on /trolley/goal ...
goal_delay: 2.0              # ... this long after the start [s] (sim.launch args of the same names)

# --- world --------------------------------------------------------------------------------------
wall_height: 2.0             # occupied map cells are walls this high [m]
occupied_threshold: 65       # OccupancyGrid value from which a cell is a wall
unknown_is_obstacle: true    # unknown cells are walls

# --- robots (both) ------------------------------------------------------------------------------
robot:
  velocity_lag: 0.10         # first-order time constant of the wheel speeds [s]
  max_accel: 1.0             # direct mode: |dv/dt| of the command [m/s^2]
  max_angular_accel: 2.0     # direct mode: |domega/dt| [rad/s^2]
  max_wheel_speed: 20.0      # wheel speed saturation [rad/s]
  slip_sigma: 0.02           # relative longitudinal slip (OU process std-dev) [-]
  yaw_slip_sigma: 0.03       # relative yaw-rate slip [-]
  slip_time_constant: 0.5    # slip correlation time [s]
  height: 0.40               # chassis height seen by the LiDARs [m]
  command_timeout: 0.5       # the drives' watchdog [s]: direct mode, an older command counts as zero;
                             # driver mode, without a wheel command for this long (the drive emulator's
                             # manager was killed) each drive quick-stops by itself (DRIVE_STOPPED event)
  quick_stop_deceleration: 60.0  # driver mode: that quick stop's deceleration [rad/s^2 of the wheel]
                             # (as quick_stop_deceleration, 0x6085, in config/base_driver.yaml)

# --- trolley stack: stiff spring-damper along its axis, robots dragged through their wheels ------
stack:
  enabled: true
  stiffness: 20000.0         # [N/m]
  damping: 2000.0            # [N s/m]
  longitudinal_admittance: 1.0e-4  # drag along the heading per newton [m/(N s)]
  lateral_admittance: 2.0e-5       # skid across the heading per newton [m/(N s)]
  detach_distance: 0.10      # |r - l| beyond this: DETACHED event [m]
  detach_bearing: 0.7854     # |phi_L|, |phi_F| beyond this: DETACHED event [rad]

# --- people (social force, Helbing & Molnar) -----------------------------------------------------
people:
  radius: 0.25               # [m]
  entry_clearance: 1.0       # one-way people enter the scene only this far from the assembly [m]
  height: 1.75               # [m]
  relaxation_time: 0.5       # [s]
  person_strength: 2.0       # A [m/s^2]
  person_range: 0.3          # B [m]
  wall_strength: 5.0
  wall_range: 0.2
  robot_strength: 4.0        # repulsion of the robots and the stack
  robot_range: 0.3
  interaction_distance: 2.0  # [m]
  anticipation_time: 2.0     # people evade the predicted closest approach within this time [s]
  anisotropy: 0.3            # weight of what is behind a person [0, 1]
  deflection: 0.6            # tangential share of the repulsion: walk around, pass on the right
  max_speed_factor: 1.3      # speed cap relative to the desired speed
  waypoint_tolerance: 0.4    # [m]
  # Queueing: people overtake a body ahead of them only where the walls leave room beside it (now
  # and where it will be when they draw level), otherwise they walk behind it at its speed.
  follow_lookahead: 4.0      # bodies up to this gap ahead are considered [m]
  follow_gap: 0.6            # gap kept behind a body that cannot be passed [m]
  follow_time: 1.0           # time constant of closing that gap [s]
  pass_clearance: 0.15       # lateral clearance wanted beside the body and beside the wall [m]
  queue_patience: 5.0        # [s] waiting behind a body that stands still and cannot be passed, then
                             # the person turns round (walks the route back; one-way walkers leave by their door)

# --- LiDAR (Ouster OS1-like, one per robot, mount from /trolley/assembly/lidar) -----------------
lidar:
  rings: 16                  # vertical channels (128 = OS1-128; slower)
  columns: 1024
  vertical_fov: 0.7854       # symmetric [rad] (45 deg)
  min_range: 0.3             # [m]
  max_range: 60.0            # [m]
  range_sigma: 0.025         # [m]
  rate: 10.0                 # [Hz]
  ground_returns: true       # floor hits are returned, as by a real sensor
  intensity_sigma: 0.05      # relative intensity noise
  intensity:                 # by material (the marker is retro-reflective)
    floor: 15.0
    wall: 40.0
    person: 25.0
    robot: 60.0
    stack: 80.0
    marker: 3000.0

# --- localization (AMCL-like, /<robot>/localization/pose) ----------------------------------------
localization:
  rate: 10.0                 # [Hz]
  position_sigma: 0.02       # [m]
  yaw_sigma: 0.01745         # [rad] (1 deg)
  latency: 0.05              # published this long after the measurement time [s]

# --- runaway detection (SimEvent RUNAWAY: "no robot moving without a controller") ---------------
# A robot has no controller while its newest /<robot>/cmd_vel -- in driver mode also its base driver's
# newest /<robot>/odom -- is older than controller_timeout; moving = true |v| > speed or |omega| >
# yaw_rate. Moving without a controller for longer than `time` raises one RUNAWAY event (and an
# ERROR); its end (stopped, or the controller back) is an INFO event.
runaway:
  speed: 0.05                # [m/s]
  yaw_rate: 0.1              # [rad/s]
  controller_timeout: 0.5    # [s]
  time: 1.0                  # [s] of sim time
