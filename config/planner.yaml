# Global path planner (trolley_hybrid_astar/PlannerNodelet): Hybrid A* for the whole assembly as
# one car-like virtual vehicle (reference point = midpoint of the robots' rotation centres,
# leader steer phiL, follower steer phiF). The assembly itself (N, l = kappa(N), dimensions,
# safety_margin, bearing_limit) comes from /trolley/assembly (config/assembly.yaml), never from here.
# Units REP 103 (m, s), angles in degrees where the name says _deg. Every key is read through one
# table (trolley_hybrid_astar/param_table.h) with its type: a wrong type (a string or a list for a
# number, 24.5 for an integer, 1 for true/false), NaN or a value out of range is a FATAL naming the
# key and the planner does not start.

# --- search grid (DESIGN.md: 0.25 m x 0.25 m x 15 deg) ---
xy_resolution: 0.25          # search cell edge [m]
heading_bins: 24             # heading bins over 360 deg (24 = 15 deg)

# --- virtual vehicle and motion primitives ---
max_steer_deg: 35.0          # |phiL|, |phiF| limit [deg]; <= bearing_limit (45 deg), margin left for the NMPC
                             # (the core's default is 40; 35 keeps the end-to-end bearings within about 38 deg)
steer_samples: 3             # steer values per robot, uniform in [-max, max] (odd, 3..11): 3 -> 9 steer pairs incl. crab
allow_reverse: true          # reverse primitives + Reeds-Shepp heuristic, shot and shortcuts instead of Dubins. Cusps are
                             # waypoints, every chord beside one within max_steer (both robots stop there; the NMPC needs
                             # max_reverse_speed > 0 in nmpc.yaml). true: goals facing into / out of a dead end or a tight
                             # turn-around plan in 1-25 ms (forward only: NO_PATH); the workspace cases keep their forward
                             # paths (0 cusps, same length) at 1.0-1.7x the time (airport 30 vs 20 ms) -- README.md

# --- costs (multiply the arc length) ---
steer_penalty: 0.05          # per unit of mean |phi| / max_steer
steer_change_penalty: 0.10   # per unit of mean |delta phi| / max_steer between consecutive primitives
crab_penalty: 5.0            # per unit of |beta| / max_steer (sideways motion). 5: the search crabs only where it
                             # must; with 0.05 two thirds of the narrow-space plans (start perturbed by the
                             # localisation noise) crabbed 15-34 deg through an S-bend -- both bearings near the
                             # steer limit at once, which the NMPC could not follow (end-to-end run stuck at x = 14.8 m)
reverse_penalty: 2.0         # multiplier for reverse arcs (only with allow_reverse)
heuristic_weight: 1.5        # f = g + w h, h = max(Dubins distance, 2D Dijkstra distance); 1 = plain A*

# --- analytic expansion, collision checking, output ---
analytic_max_length: 12.0    # longest Dubins/Reeds-Shepp shot to the goal that is tried [m]
collision_step: 0.05         # max motion of any footprint point between two collision checks [m]
waypoint_spacing: 0.25       # spacing of the /trolley/global_path poses [m]
smooth: true                 # shortcut the path with curvature-feasible, collision-checked curves
smoothing_radius_factor: 1.5 # preferred turning radius of the shortcuts / minimum turning radius
smoothing_max_length: 15.0   # longest shortcut tried [m]
curvature_blend: 0.0         # not in the paper: poses averaged over this window of arc length, so the curvature
                             # ramps instead of stepping where arcs meet (an S-bend's full-left/full-right flip asks
                             # both robots to turn in place under the stack); collision- and steer-checked, 3/4, 1/2,
                             # 1/4 of it tried next, else the path stays unblended [m]; 0: off. Off: with 1.0 the
                             # narrow space passed 6 of 10 end-to-end runs at 2-3x (5 of 6 without), populated hall 3 of 3

# --- budget ---
max_expansions: 400000       # node expansions before giving up (result TIMEOUT)
time_budget: 2.0             # planning time budget per request [s] (result TIMEOUT)

# --- occupancy interpretation ---
occupied_threshold: 65       # cells >= this (0..100) are obstacles
unknown_is_occupied: true    # -1 cells are obstacles

# --- action server (trolley/transport) ---
# A new goal is validated before it is accepted (frame, finite, inside the map, footprint free):
# an invalid one is REJECTED with its code and the running transport goes on; a valid one preempts it.
position_tolerance: 0.3      # default goal tolerance of the reference point [m] (goal field 0 = this)
stop_speed: 0.02             # both robots' |v| below this = stopped, needed for SUCCEEDED [m/s]
state_timeout: 0.5           # /trolley/state older than this is stale (result NO_STATE) [s]
link_patience: 30.0          # /trolley/state stale or invalid this long while transporting (on the robots: their link
                             # down, the follower's odometry and marker stale, or the follower computer rebooting; both
                             # robots are stopped meanwhile) -> the goal is ABORTED, result NO_STATE, message "link to
                             # the follower lost for N s (...); robots stopped", path withdrawn. Shorter outages resume
                             # by themselves. 0: wait for ever [s] (the two-machine bed's follower reboot: state back 13 s after the kill)
monitor_rate: 5.0            # progress feedback, goal check, blocked-path check [Hz]
frame_id: map                # planning frame of goals, /map and /trolley/global_path

# --- replanning around unmapped static objects (issue 19; ReplanParams, replan.h, own table) ---
# The obstacle detector reports an object that is not person-like and stays still for longer than
# its tracker/static_time (config/obstacles.yaml, 3 s) as CLASS_STATIC. Those objects are stamped as
# discs (radius + inflation) over /map (the local layer); the monitor (monitor_rate) then finds the
# rest of the path blocked and the planner replans from the predicted pose (the current path
# propagated over lookahead_time at the current speed; the current pose when standing) to the goal;
# the new path keeps the part being driven, so the assembly does not jerk. Feedback: phase
# REPLANNING, then EXECUTING with `replans` and `status`. No way around: the published path stops
# stop_distance before the blockage (the assembly stands still), feedback BLOCKED_WAITING, a replan
# every retry_period; if the object leaves (it is cleared clear_time after it was last reported
# static) the transport continues; after `patience` the goal ends with result BLOCKED and a message
# naming the object. People are never in the layer (the behaviour selector yields to them).
# New goals are validated against /map + the layer (a goal on a parked cart: GOAL_IN_COLLISION).
# The behaviour selector ignores CLASS_STATIC objects (config/fsa.yaml ignore_static: true) because
# this planner routes around them: with enabled: false set ignore_static: false there, or nothing
# stops for a parked cart.
replanning:
  enabled: true              # subscribe /trolley/obstacles and use its CLASS_STATIC objects
  inflation: 0.15            # added to an object's radius (track noise; the footprint has its own
                             # safety_margin) [m]
  clear_time: 1.5            # an object not reported as static for this long leaves the layer [s]
  move_tolerance: 0.2        # a layer object that moved, grew or shrank more than this is stamped anew (map rebuilt) [m]
  max_obstacles: 50          # static objects in the layer at most (further new ones are ignored) [-]
  lookahead_time: 1.0        # a replan while moving starts this far ahead on the current path [s]
  stop_distance: 0.5         # the truncated path ends this far (arc length) before the blockage [m]
  retry_period: 1.0          # while blocked, replan this often [s]
  patience: 30.0             # blocked for this long: the transport ends with result BLOCKED [s]
