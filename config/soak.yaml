# Randomized soak and fault campaign (scripts/soak, trolley_bringup/soak_*.py; issue 17 sections 2-3).
# Every random choice below is drawn from one master seed (scripts/soak --seed), so a campaign is
# reproducible; every failing run is saved as a scenario YAML that replays it exactly.
# Poses are of the assembly reference point [m, m, rad]; times are sim seconds unless named _wall_s.

# --- how each run is launched (launch/sim.launch) ---------------------------------------------------
run:
  real_time_factor: 2.0        # as the end-to-end rostests (src/trolley_bringup/test/*.test): lock-step at 2x
  lockstep: true
  actuation: driver            # cmd_vel -> base driver -> CAN/UDP -> drive emulator (the drive faults need it)
  isolate_network: true        # each run in its own network namespace (unshare --net; needs root): its master,
                               # nodes and fixed UDP CAN ports cannot meet another launch on this machine
  master_port_base: 23411      # run k uses ROS master port master_port_base + k % master_port_span
  master_port_span: 400
  startup_wall_s: 120.0        # no /clock within this wall time: the run failed to start ("no_clock")
  wall_per_sim_s: 1.0          # per-run wall limit = startup_wall_s + wall_per_sim_s x the recorder's limit
  wall_timeout_margin_s: 120.0 # (2 x the scenario's duration) + this; beyond it the whole process group
                               # is killed (SIGINT, then SIGKILL) and the run counts as "hung"
  stall_wall_s: 30.0           # sim time frozen this long (the simulator died): the run ends as "hung" at once
  shutdown_wall_s: 20.0        # SIGINT to the launch's process group, SIGKILL after this long
  settle_s: 3.0                # after a terminal transport result, watch this long before ending the run
  udp_ports: [20001, 20002, 20011, 20012]  # the drivers' and emulators' fixed ports (launch/include/*.launch)
  udp_wait_wall_s: 60.0        # without isolate_network: wait this long for another launch to release them
  keep_logs: failures          # failures | all | none: keep each run's launch.log

# --- the randomized scenarios -------------------------------------------------------------------
generate:
  maps: [tracking_area, narrow_space, populated_hall, airport_terminal]   # maps/<name>.yaml, drawn uniformly
  trolleys: [3, 12]            # N, uniform integer, inclusive
  people: [0, 20]              # total number of people, uniform integer, inclusive
  goal_distance: [4.0, 20.0]   # straight-line start-goal distance [m] (the tracking area limits it to ~8 m)
  cardinal_yaw_share: 0.25     # share of start/goal yaws drawn from {0, pi/2, pi, -pi/2} (pi exercises the
                               # planner's SO2 bounds, issue 17 section 1); the rest uniform in [-pi, pi)
  start_clearance: 0.20        # clearance of the exact footprint at start and goal beyond the planner's
                               # safety_margin (config/assembly.yaml) [m]
  speed_profiles:              # drawn uniformly: the paper's two settings
    narrow_space: {leader_v_max: 0.6, follower_v_max: 0.7, w_max: 1.0, a_max: 0.5, alpha_max: 1.0}
    populated_hall: {leader_v_max: 0.5, follower_v_max: 0.58, w_max: 1.0, a_max: 0.4, alpha_max: 0.8}
  expected_speed: 0.25         # [m/s]: scenario duration = base_duration + (geodesic length + turn_length x
  base_duration: 30.0          # |heading change|) / expected_speed + wait_per_person x people/max [s]
  turn_length: 3.0             # [m/rad]                        (the recorder's time limit is twice the duration)
  wait_per_person: 1.0         # [s]
  sample_attempts: 4000        # pose samples per start or goal
  pair_attempts: 60            # start/goal pairs tried per run before a new map is drawn
  person:
    radius: 0.25               # config/sim.yaml people/radius [m]
    clearance: 0.15            # waypoints this far from walls beyond the radius [m]
    region_margin: 8.0         # routes stay in the box around start and goal grown by this [m]
    keep_out: 1.0              # waypoints this far from the start and goal footprints [m]
    segment_keep_out: 0.6      # route segments this far from the start and goal footprints [m]
    group_size: [1, 3]
    waypoints: [2, 4]
    leg_length: [3.0, 15.0]    # [m]
    speed: [0.5, 1.4]          # [m/s]
    speed_sigma: 0.1
    spacing: [1.5, 3.0]        # [m]
    start_time: [0.0, 30.0]    # [s]
    loop_share: 0.5
    park_clearance: 2.5        # a one-way route's last waypoint (where its people stay) this far from the
                               # start-goal line [m]
  fault_time: [6.0, 0.5]       # fault start uniform in [6 s, max(7 s, 6 s + 0.5 x expected travel time)]

# --- pass criteria of a run ----------------------------------------------------------------------
checks:
  min_person_distance_m: 0.3   # issue 17 target (any body of the assembly)
  moving_speed: 0.05           # |v| above this = moving [m/s]
  cmd_fresh_s: 1.0             # runaway: moving although the robot's last cmd_vel is older than this ...
  runaway_grace_s: 1.5         # ... or this long after its driver / manager was killed (drives stop in 0.5 s; an
                               # unloaded driver counts from the unload call's return, when it is gone)
  stop_within_s: 3.0           # expected "stop": both robots at rest this soon after the fault
  hold_s: 8.0                  # ... and still at rest this long later (then the run ends)
  wait_for_motion_s: 20.0      # a drive or process fault is injected once the assembly moves after its time (at
                               # most this much later): the robots often wait for people, and a fault at rest
                               # tells little; the simulator injects the scenario's faults at their exact time
  log_window_s: 5.0            # the clear log line / diagnostics status must come within fault end + this

# --- the faults (issue 17 section 3) ---------------------------------------------------------------
# kind: scenario (a `faults:` entry of the scenario, injected by the simulator), drive (a std_msgs/String
# on drive_topic, parsed by the drive emulator), process (done by the soak's runner at the fault's sim time).
# expected: continue  = recovery and continue: the goal is reached;
#           stop      = coordinated stop: both robots at rest within checks/stop_within_s and staying at rest;
#           abort     = coordinated stop and the transport ends (not SUCCEEDED) with a non-empty message.
# Every fault must also end with no collision, no detachment, no runaway robot, a WARN-or-worse log line
# matching `log` (regex, case-insensitive; null = none required) and a /diagnostics status of at least
# `diagnostics` (OK | WARN | ERROR | STALE; null = none required), both from the fault's start to
# its end + checks/log_window_s.
faults_share: 0.3              # share of the runs with one injected fault (scripts/soak --faults-share)
log_exclude: "inject"         # log lines about the injection itself do not count as the stack's reaction
drive_topic: "/{robot}_drive_emulator/inject_fault"   # the emulator nodelet is <robot>_drive_emulator
                                                        # (launch/include/drive_emulator.launch)
driver_nodelet: "/{robot}_base_driver"                 # launch/include/base_driver.launch
driver_manager: "/{robot}_manager"                     # launch/sim.launch
faults:
  can_loss:
    kind: drive
    command: "can_loss fraction={fraction} duration={duration}"
    fraction: [0.1, 0.4]
    duration: [1.0, 3.0]
    expected: continue         # the drives' 0.5 s deadlines ride through random loss of 40 % of 50 Hz frames
    log: "can frame|frames? lost|loss|timeout|missed"
    diagnostics: WARN
  latency:
    kind: drive
    command: "latency delay={delay} duration={duration}"
    delay: [0.02, 0.08]
    duration: [1.0, 3.0]
    expected: continue
    log: "latency|late|delay|stale|timeout"
    diagnostics: WARN
  emcy:
    kind: drive
    command: "emcy code={code}"
    code: ["0x2310", "0x3210", "0x4310"]   # over-current, DC-link over-voltage, drive over-temperature
    duration: [0.0, 0.0]
    expected: continue         # the driver resets the fault (back-off) after a coordinated stop
    log: "emcy|fault|0x2310|0x3210|0x4310"
    diagnostics: ERROR
  heartbeat_loss:
    kind: drive
    command: "heartbeat_loss duration={duration}"
    duration: [1.0, 2.0]
    expected: continue         # quick stop of both drives, coordinated stop, re-enable when it returns
    log: "heartbeat"
    diagnostics: ERROR
  driver_killed:
    kind: process
    action: unload_driver      # /<robot>_manager/unload_nodelet /<robot>_base_driver (killing the leader's
                               # manager would take the simulator with it)
    duration: [0.0, 0.0]
    expected: stop             # the drives quick-stop on their own within 0.5 s (CiA 301 consumer heartbeat,
                               # RPDO deadline); the other robot stops with it (coordinated)
    log: "stale|timeout|heartbeat|lost|silent|not received"
    diagnostics: ERROR
  follower_manager_killed:
    kind: process
    action: kill_manager       # kill -9 the follower's nodelet manager (driver, emulator, marker extractor)
    robots: [follower]
    duration: [0.0, 0.0]
    expected: stop
    log: "stale|timeout|heartbeat|lost|silent|not received"
    diagnostics: ERROR
  nmpc_starved:
    kind: process
    action: cpu_hog            # busy processes at the NMPC's priority for `duration` wall seconds
    processes: 2               # on this 2-core machine: both cores contended
    robots: [leader]
    duration: [3.0, 8.0]
    expected: continue         # lock-step keeps sim time meaningful; overrun solves fall back safely
    log: null                  # none required: with lock-step the solves (p99 ~15 ms) rarely overrun the
    diagnostics: null          # 33 ms budget, and a run without an overrun has nothing to report
  localization_dropout:
    kind: scenario
    localization: truth        # the fault drops the simulator's pose stream, which feeds the EKF only with
                               # localization:=truth (with our localizer it seeds the first pose only)
    duration: [2.0, 2.0]
    expected: continue         # the EKF coasts on odometry and the relative marker measurement
    log: "(localization|pose).*(stale|lost|missing|silent|timeout)|stale"
    diagnostics: WARN
  localization_jump:
    kind: scenario
    localization: truth        # as localization_dropout
    duration: [2.0, 2.0]
    jump: 0.5                  # |(dx, dy)| [m], random direction
    dyaw: [-0.05, 0.05]        # [rad]
    expected: continue         # rejected as an outlier or absorbed without a detachment
    log: "jump|outlier|reject|gated|innovation"
    diagnostics: WARN
  marker_occlusion:
    kind: scenario
    robots: [follower]         # the follower's LiDAR sees the marker
    duration: [3.0, 3.0]
    expected: continue         # the EKF keeps both poses; the relative measurement returns
    log: "marker.*(stale|lost|missing|occlu|not seen|timeout)"
    diagnostics: WARN
  lidar_dropout:
    kind: scenario
    duration: [1.0, 1.0]
    expected: continue         # obstacle data stale: stop (coordinated), then continue when the scans return
    log: "(lidar|cloud|points|scan).*(stale|lost|missing|empty|timeout|silent)|stale"
    diagnostics: WARN
  slip_burst:
    kind: scenario
    duration: [1.0, 3.0]
    factor: [3.0, 8.0]
    expected: continue
    log: null                  # slip is not observable as such
    diagnostics: null

# --- named overrides (scripts/soak --profile NAME): the fixed-seed soak of `make test` -------------
profiles:
  quick:                       # a few short runs, under 8 min of wall time in total
    generate:
      maps: [tracking_area, populated_hall]
      trolleys: [3, 6]
      people: [0, 6]
      goal_distance: [3.0, 6.0]
      person:
        loop_share: 0.0        # one-way crossings only: a person pacing in front blocks the transport for good
                               # (the behaviour selector waits, nothing gives up), which is not what this checks
    faults_share: 0.5
    fault_types: [localization_dropout, slip_burst, localization_jump]
  campaign:                    # the long campaign within a session (SOAK_PROFILE=campaign): lock-step at up to
    run:                       # 3x (the simulator waits for every NMPC cycle, so solve budgets and timeouts
      real_time_factor: 3.0    # stay in sim time; 3x leaves headroom: at 4x (3.3-3.9 reached) a second busy process
                               # starved the stack, the simulator ran free of the lock-step and runs failed)
