# Behavior selector (trolley_fsa/FsaNodelet), the paper's finite-state automaton.
# Units REP 103 (m, rad, s). Every value is also exposed through dynamic_reconfigure and checked by
# trolley_fsa::SelectorParams::validate() (a bad value names the parameter and is rejected; at start-up a
# non-numeric, NaN or inconsistent value is a FATAL naming the key and the nodelet does not load).
#
# Region of interest (paper): O = {(rho, delta) : rho in [rho_min, rho_max], delta in
# [roi_delta_min, 2pi - roi_delta_min]}, polar coordinates of an obstacle about the leader's
# rotation centre; delta is measured from the direction leader -> follower (back along the
# stack), so delta = pi is straight ahead. Front O1: delta in [front_delta_min, 2pi - front_delta_min];
# sides O2 = O \ O1.

rate: 10.0                  # /trolley/behavior publishing rate, ROS time [Hz]
marker_frame: map           # frame of /trolley/fsa/roi_markers

rho_min: 0.5                # inner radius, measured to the obstacle's edge (centre distance - radius) [m]
rho_max: 4.0                # outer radius [m]
roi_delta_min: 1.0471975511965976    # pi/3 (paper) [rad]
front_delta_min: 2.0943951023931953  # 2pi/3 (paper) [rad]

hysteresis_rho: 0.2         # an obstacle already in O leaves it only this far beyond a radial border [m]
hysteresis_delta: 0.0873    # same on the angular borders, incl. front/side (5 deg) [rad]
min_dwell: 1.0              # minimum time in a mode before a transition that RAISES the speed [s]
                            # (transitions that lower it, e.g. to Deceleration, fire at once)
clear_time: 2.0             # Waiting resumes only after the region has been clear this long [s]
data_clear_time: 0.5        # after missing, stale or invalid data (LiDAR silent, the robots' link dropped, state
                            # invalid): fresh data showing the region clear this long suffice, with clear_time
                            # since the last detection; the two-machine 1 s link drop resumed 2.3 s after the
                            # link's return when every block needed clear_time [s]

obstacle_timeout: 0.5       # /trolley/obstacles older than this (or none yet) = blocked -> Deceleration [s]
state_timeout: 0.5          # /trolley/state older than this (or not valid) = blocked [s]

limited_speed_scale: 0.5    # Limited Navigation's lower speed limit, factor on vmax [-]
decel_ramp_time: 1.0        # Deceleration ramps speed_scale from the previous mode's value to 0 [s]
stop_speed: 0.03            # both robots |v| below this = stopped -> Waiting [m/s]
stop_omega: 0.05            # both robots |omega| below this = stopped [rad/s]
ignore_static: true         # ROI and fields ignore CLASS_STATIC obstacles: the planner plans around them (its
                            # replanning/enabled must then be true) and passes them closer than protective_distance
static_stop_distance: 0.1   # ...but a static object closer than this to a swept body still stops the assembly [m]
                            # (a wrong plan or an overshoot at a cut path never drives into a parked cart)

# Protective fields around the WHOLE assembly (ISO 3691-4 style warning/protective fields; not in the
# paper, added on top of its ROI, which looks ahead of the leader only). The bodies are both chassis and
# the stack between the rotation centres (geometry from /trolley/assembly), grown along the area they
# sweep in the next sweep_horizon seconds: the NMPC's predicted plans (/trolley/nmpc/*_plan) when fresh,
# else the current velocities of /trolley/state. d = distance of an obstacle's edge to the nearest swept body:
#   d < protective_distance                -> Deceleration (coordinated stop), then Waiting
#   protective <= d < warning_distance     -> Limited Navigation, speed_scale from warning_min_speed_scale
#                                             (at the protective border) up to 1 (at the warning border)
# The ROI and the fields are evaluated together; the more restrictive output wins.
protective_distance: 0.4    # [m]; > the 0.3 m minimum person distance the soak requires
warning_distance: 1.0       # [m]; must exceed protective_distance + field_hysteresis
field_hysteresis: 0.1       # an obstacle in a field leaves it only this far beyond the border [m]
warning_min_speed_scale: 0.3  # speed scale at the protective border [-]
sweep_horizon: 1.0          # the fields cover the motion of the next this many seconds [s]
plan_timeout: 0.3           # NMPC plans older than this are ignored (velocities extrapolated instead) [s]
plan_dt: 0.1                # time between plan poses when they carry no per-pose stamps: the NMPC's dt [s]
sweep_resolution: 0.05      # largest gap between sweep samples at a body's edge [m]
ignore_behind_tail: true    # fields ignore obstacles behind the follower's rear (the assembly's tail) that the
                            # next second's motion does not approach: the assembly never reverses, and a person
                            # queueing behind a stopped assembly would otherwise hold it in Waiting for ever

# Passing people where there is room (issue 19; not in the paper). A PERSON in the front O1 is passed
# (mode PASSING=4: speed_scale = passing_speed_scale, no hold; the NMPC keeps the social distance from
# its predicted people) instead of waited for, when on one side of it, over pass_check_length before
# and after it along the path ahead (the NMPC's leader plan, else the ray ahead of the leader):
#   free distance to the map's first occupied/unknown cell (from /map, latched)
#     >= person radius (+ its lateral motion over pass_time_horizon) + social_distance
#        + assembly width + pass_wall_margin   (+ pass_hysteresis to START passing)
# and, while the path has still to move aside by `shift` to keep the social distance, the time to
# meet the person t >= pass_min_time and shift (+ pass_hysteresis to start) <= pass_lateral_speed t.
# Otherwise (the 1.8 m gaps of narrow_space, a head-on walker close ahead, no map, anything that is
# not a person) the automaton yields exactly as before; the protective field still stops the assembly.
pass_people: false          # false: the paper's automaton (yield to everything in front). Off by default: with
                            # passing on, the airport run touched a wall twice while swerving (2026-12-25);
                            # on in populated_hall_crowd.test and scripts/compare-pass-yield (sim.launch pass_people:=true)
social_distance: 0.8        # person's edge to the assembly's edge while passing [m]; > protective_distance
                            # + field_hysteresis
passing_speed_scale: 0.5    # speed scale while passing [-]
pass_wall_margin: 0.15      # kept between the passing assembly and the map's obstacles [m]
pass_check_length: 1.5      # the room must exist this far before and after the person along the path [m]
pass_time_horizon: 3.0      # the person's lateral (crossing) motion is predicted over this time [s]
pass_min_time: 1.5          # a person met sooner than this while the path is not yet aside: yield [s]
pass_lateral_speed: 0.3     # assumed speed at which the NMPC moves the assembly aside [m/s]
pass_hysteresis: 0.2        # starting to pass needs this much more room and shift margin than going on [m]

# The front against the planned route (not in the paper). The paper's O1 is a 120 deg sector up to rho_max: it holds
# people walking 2-3 m beside the path, and in a busy hall the sector is never clear for clear_time (the soak's
# populated runs waited until their time ran out). With the planner's route (/trolley/global_path), an obstacle in O1
# is "in front" only when it, or its constant-velocity prediction over front_time_horizon, comes within front_corridor
# (edge to edge) of the assembly moved along the route ahead; the others count as side obstacles (Limited
# Navigation). The protective fields still stop for anything near a swept body.
path_front: true            # false: O1 as the paper (every obstacle in the sector is in front)
front_corridor: 0.8         # [m]; the social distance of passing (issue 19): a person beside the route at least this
                            # far from the assembly's edge is passed without leaving the route
front_time_horizon: 2.0     # [s]; a walker 2.8 m beside the route crossing it at 1.4 m/s counts at once
route_max_offset: 1.5       # [m]; the stack's midpoint farther from the route (a new goal's route not yet
                            # received, the NMPC far off): O1 as the paper
gap_margin: 1.0             # [s]; gap acceptance: a person crossing the corridor who will have left it this long
                            # before the assembly gets there (its distance over the assembly's speed, at least
                            # gap_min_speed) is not in front: the soak's crowded runs stopped for every crosser 3-4 m
                            # ahead; 0: off (every person in the corridor within front_time_horizon is in front)
gap_min_speed: 0.3          # [m/s]; standing in Waiting, a crosser 3 m ahead has 10 s to clear the corridor

# Inching (not in the paper): people standing or milling about in the corridor ahead wait for a waiting
# assembly as much as it waits for them (the soak's crowded narrow-space runs waited until their time ran
# out). Held in Waiting for inch_after by people or unknown obstacles in front alone (no static object, no
# protective field, no data problem), all at least inch_distance (+ hysteresis_rho to start) from the ROI
# origin, also the nearest where its speed toward it takes it in inch_time_horizon: Limited Navigation at
# inch_speed_scale, until something in front is nearer than inch_distance (Deceleration, Waiting) or the front
# clears.
inch_after: 0.0             # [s]; 0: off (wait as the paper's automaton), the default: in the 63-run campaign on
                            # seed 1 with inch_after 4 (2026-12-25) it reached no more goals (42 of 61, as without)
                            # (wall contacts 11 against 5: the NMPC's tracking in narrow-space turns, 2 of its 4
                            # new ones also with inching off); 4.0 to try it
inch_distance: 1.5          # [m]; rho to the nearest front edge (from the leader's rotation centre, the
                            # follower's when reversing): about 1.1 m from the chassis' edge
inch_speed_scale: 0.25      # [-]; 0.125 m/s at the soak's 0.5 m/s
inch_time_horizon: 1.0      # [s]; a walker heading for the assembly at 1.3 m/s is waited for from 3 m
