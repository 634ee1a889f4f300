# An event raised by the simulator.
uint8 COLLISION=0              # two bodies touch (see body_a, body_b)
uint8 DETACHED=1               # the stack detached or broke (|e_p| or a bearing beyond its limit)
uint8 FAULT_INJECTED=2         # a scenario fault starts or ends (localization jump, drive fault, ...):
                               # body_a = robot, body_b = fault type (e.g. "marker_occlusion"),
                               # value = its duration [s] (0 = to the end of the run); description
                               # "fault start: <type> on <robot> for <d> s ..." or "fault end: <type> on
                               # <robot> after <d> s"
uint8 INFO=3                   # anything else worth logging (a quick stop or a runaway ended, map mismatch)
uint8 RUNAWAY=4                # a robot moved without a controller: |v| > runaway/speed or |omega| >
                               # runaway/yaw_rate continuously for runaway/time (1 s) while its newest
                               # cmd_vel (driver mode: or its base driver's odom) is older than
                               # runaway/controller_timeout (0.5 s). Once per episode; body_a = robot,
                               # value = |v| [m/s]; the episode's end is an INFO "runaway of the ... ended"
uint8 DRIVE_STOPPED=5          # driver mode: no wheel command for robot/command_timeout (the drive emulator
                               # is gone), the robot's drives quick-stop by themselves; body_a = robot,
                               # value = the faster wheel's speed then [rad/s]

Header header                  # stamp: sim time of the event; frame_id: map
uint8 type                     # one of the constants above
string body_a                  # e.g. "leader", "follower", "stack", "wall", "person_3"
string body_b
geometry_msgs/Point position   # where it happened, map frame [m]
float64 value                  # the quantity that crossed its limit (e.g. e_p [m], bearing [rad])
string description             # human-readable
