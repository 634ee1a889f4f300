# Output of the behavior selector (finite-state automaton of the paper).
uint8 NAVIGATION=0             # nothing in the region of interest: full speed
uint8 LIMITED_NAVIGATION=1     # something beside the stack (O2): lower speed limit
uint8 DECELERATION=2           # something in front (O1) or obstacle data stale: smooth stop
uint8 WAITING=3                # stopped, waiting until the region has been clear long enough (or at the goal)
uint8 PASSING=4                # a person ahead is passed at the social distance (the NMPC keeps it); speed limited

Header header                  # stamp: decision time
uint8 mode                     # one of the constants above
float64 speed_scale            # factor in [0, 1] applied to both robots' velocity limits [-]
bool hold                      # true: the NMPC must bring both robots to a coordinated stop and stay
int32 obstacle_id              # id of the obstacle that caused the mode, -1 if none
string reason                  # human-readable cause, e.g. "person 7 in front at 2.1 m"
