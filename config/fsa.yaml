# Behavior selector (trolley_fsa/FsaNodelet), the paper's finite-state automaton.
# Units REP 103 (m, rad, s). Every value is also exposed through dynamic_reconfigure and checked by
# trolley_fsa::SelectorParams::validate() (a bad value names the parameter and is rejected).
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

obstacle_timeout: 0.5       # /trolley/obstacles older than this (or none yet) = blocked -> Deceleration [s]
state_timeout: 0.5          # /trolley/state older than this (or not valid) = blocked [s]

limited_speed_scale: 0.5    # Limited Navigation's lower speed limit, factor on vmax [-]
decel_ramp_time: 1.0        # Deceleration ramps speed_scale from the previous mode's value to 0 [s]
stop_speed: 0.03            # both robots |v| below this = stopped -> Waiting [m/s]
stop_omega: 0.05            # both robots |omega| below this = stopped [rad/s]
ignore_static: true         # ignore CLASS_STATIC obstacles (static ones are the planner's)
