# An event raised by the simulator.
uint8 COLLISION=0              # two bodies touch (see body_a, body_b)
uint8 DETACHED=1               # the stack detached or broke (|e_p| or a bearing beyond its limit)
uint8 FAULT_INJECTED=2         # a scenario fault was injected (localization jump, drive fault, ...)
uint8 INFO=3                   # anything else worth logging

Header header                  # stamp: sim time of the event; frame_id: map
uint8 type                     # one of the constants above
string body_a                  # e.g. "leader", "follower", "stack", "wall", "person_3"
string body_b
geometry_msgs/Point position   # where it happened, map frame [m]
float64 value                  # the quantity that crossed its limit (e.g. e_p [m], bearing [rad])
string description             # human-readable
