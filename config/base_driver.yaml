# Chassis driver (trolley_base_driver/BaseDriverNodelet) and its drive emulator
# (trolley_base_driver/DriveEmulatorNodelet). Both load this file, so node ids, polarity and
# encoder resolution always agree. Wheel radius and separation are NOT here: they come from
# /trolley/assembly (config/assembly.yaml, robot/wheel_radius and robot/wheel_separation).
# Units REP 103: metres, radians, seconds. CANopen CiA 301 + CiA 402 profile velocity mode.

# --- the two wheel drives (left wheel at +y, right at -y of base_link)
left:
  node_id: 1          # CANopen node id 1..127
  polarity: 1         # +1: positive motor counts roll the robot forward; -1: motor mounted mirrored
  rpdo_cob_id: 0      # RPDO1 (controlword 0x6040 + target velocity 0x60FF); 0 = 0x200 + node id
  tpdo1_cob_id: 0     # TPDO1 (statusword 0x6041 + velocity actual 0x606C); 0 = 0x180 + node id
  tpdo2_cob_id: 0     # TPDO2 (position actual 0x6064); 0 = 0x280 + node id
right:
  node_id: 2
  polarity: -1
  rpdo_cob_id: 0
  tpdo1_cob_id: 0
  tpdo2_cob_id: 0

counts_per_rev: 4096        # encoder increments per motor revolution; velocity unit = increments/s
gear_ratio: 1.0             # motor revolutions per wheel revolution (hub motors: 1)

# Drive-side ramps written by SDO at start-up [rad/s^2 of the wheel] (0x6083, 0x6084, 0x6085).
# drive_deceleration must not clip the driver's own ramps: linear/max_deceleration + angular/max_deceleration
# * wheel_separation / 2 = 5.0 + 10.0 * 0.21 = 7.1 m/s^2 at the wheel = 84 rad/s^2 (wheel_radius 0.085 m).
drive_acceleration: 30.0
drive_deceleration: 90.0
quick_stop_deceleration: 90.0
# 0x605A: 2 = ramp down then "switch on disabled" (re-enable 2-3-4); 6 = ramp down and stay in
# "quick stop active" (re-enable with transition 16).
quick_stop_option_code: 6

# --- command limits applied to cmd_vel (as diff_drive_controller). Commands beyond max_* are
# clamped; beyond reject_velocity (or non-finite) they are ignored with a throttled warning.
linear:
  max_velocity: 1.0         # [m/s]
  max_acceleration: 1.0     # [m/s^2]
  max_deceleration: 5.0     # [m/s^2], also the watchdog's ramp to zero and the NMPC's blind stop (both robots
                            # alike: the leader's coordinated stop when the follower's odometry goes stale). The
                            # issue-21 budget (both stopped within 0.6 s of a link drop at 0.6 m/s): the trigger
                            # (0.06-0.13 s) + ramp 0.12 + the wheels' lag (0.1 s) down to 0.02 m/s 0.27 + stack drag;
                            # 1.5 took 0.84-0.9 s. Normal driving stays at the NMPC's a_max
                            # (0.8): this only shapes the blind stops
  reject_velocity: 3.0      # [m/s]
angular:
  max_velocity: 2.0         # [rad/s]
  max_acceleration: 3.0     # [rad/s^2]
  max_deceleration: 10.0    # [rad/s^2]; a blind stop from 1 rad/s takes 0.1 s, within the linear ramp's 0.14 s
  reject_velocity: 6.0      # [rad/s]
max_wheel_velocity: 15.0    # per-wheel bound [rad/s]; both wheels scaled to keep the curvature

# --- timing (all on ROS time: the driver runs on /clock in simulation)
control_rate: 50.0          # control cycle and odometry rate [Hz]
cmd_timeout: 0.12           # watchdog: no cmd_vel for this long -> ramp to zero, then quick stop [s]. The NMPC
                            # sends at 30 Hz and repeats the command at 90 Hz between its cycles (config/nmpc.yaml
                            # cmd_repeat_rate): 10.8 repeat periods, 3.6 cycles; the largest gap on the two-machine
                            # bed (2 cores, load 15-25, 30 Hz) was 0.08 s. Matched to the leader (leader.launch
                            # odom_timeout 0.12: the follower's odometry arrives 0.02-0.06 s old, then the NMPC stops
                            # on the invalid state at once: its drives brake 0.10-0.14 s after a link drop), so both
                            # robots start braking together: the follower's last command arrives 0-11 ms before the
                            # drop, its drives brake 0.12-0.14 s after it. With 0.15 (and 30 Hz, no repeats) the
                            # follower braked 0.11-0.16 s after the drop, up to 0.05 s after the leader, and the
                            # stack's spring dragged whichever braked first above 0.02 m/s up to 0.1 s longer
                            # (stopped after 0.58-0.62 s) (README, deployment: the stop's timeline)
heartbeat_period: 0.1       # heartbeat producer time written to the drives (0x1017) [s]
heartbeat_timeout: 0.35     # a drive is lost after this long without heartbeat -> stop + ERROR [s]
feedback_timeout: 0.2       # TPDO silence tolerated from an operational drive [s]
sdo_timeout: 0.1            # per expedited SDO transfer [s]
sdo_retries: 2              # retries before the configuration fails (retried after config_retry_backoff)
config_retry_backoff: 1.0   # [s]
state_transition_timeout: 0.5   # each CiA 402 transition must complete within this [s]
fault_reset_backoff: 0.5        # first fault reset after this; doubles per failed reset [s]
fault_reset_backoff_max: 8.0    # [s]
reopen_backoff: 0.5             # bus-off / socket error: first reopen after this; doubles [s]
reopen_backoff_max: 5.0         # [s]
use_sync: true              # send SYNC after the RPDOs each cycle; TPDOs synchronous (type 1)
tpdo_event_period_ms: 20    # TPDO event timer when use_sync is false [ms]

# --- the drives supervise the driver (CiA 301 heartbeat consumer + RPDO deadline, CiA 402 abort
# connection option): if the driver dies or goes silent the wheels quick-stop by themselves.
# Budget at full wheel speed (15 rad/s): deadline 0.2 + one cycle 0.02 + ramp 15 / 90 = 0.39 s < 0.5 s.
master_node_id: 127             # our own node id: heartbeat COB-ID 0x700 + id (must differ from the drives)
master_heartbeat_period: 0.05   # heartbeat we produce [s] (>= 1 / control_rate)
master_heartbeat_timeout: 0.25  # written to each drive's consumer heartbeat time 0x1016:1 [s]
rpdo_deadline: 0.2              # written to each drive's RPDO1 event timer 0x1400:5 (deadline) [s]
abort_connection_option_code: 3 # 0x6007: 1 fault, 2 disable voltage, 3 quick stop (0x6085 ramp)
drive_stop_hold: 0.5            # a drive stopped on its own: both held this long, then a fresh cmd_vel re-enables [s]
log_throttle: 1.0               # repeated log lines of one kind (same drive and EMCY code, ...) at most this often [s]

# --- odometry output (nav_msgs/Odometry, frame <robot>/odom, child <robot>/base_link)
publish_tf: true
# diagonal of the 6x6 covariances (x, y, z, roll, pitch, yaw); large values = not measured
pose_covariance_diagonal: [0.001, 0.001, 1000000.0, 1000000.0, 1000000.0, 0.01]
twist_covariance_diagonal: [0.001, 0.001, 1000000.0, 1000000.0, 1000000.0, 0.01]

# --- drive emulator only
update_rate: 100.0          # emulator step rate [Hz]
wheel_state_timeout: 0.5    # /<robot>/wheels/state older than this -> drives integrate themselves [s]
drop_probability: 0.0       # random loss of each transmitted frame (dropout experiments) [0, 1)
seed: 1                     # RNG seed of the frame loss (and of can_loss bursts on ~inject_fault)
