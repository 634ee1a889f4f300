# Collaborative NMPC (src/trolley_nmpc), loaded into the nodelet's private namespace.
# The assembly (N, l = kappa(N), dimensions) comes ONLY from /trolley/assembly (config/assembly.yaml).
# Units REP 103. Paper defaults: T = 20, dt = 0.1 s, >= 30 Hz. Entries marked (dyn) are also
# live-tunable through dynamic_reconfigure (cfg/Nmpc.cfg); the rest need a restart.

# --- timing ---
rate: 30.0                 # control rate: one solve and one command per period [Hz]
horizon: 20                # T, number of prediction steps [-]
dt: 0.1                    # prediction step [s]; must be >= 1 / rate
# Staleness (src/trolley_nmpc/include/trolley_nmpc/staleness.h): a message is stale when older than its
# timeout in ROS time (sim time), the clock of the simulated robots and of every watchdog downstream; the
# warning gives its wall-clock age too (much smaller: its producer was starved, not dead).
state_timeout: 0.2         # /trolley/state invalid, or older than this -> coordinated stop without a state, at
                           # the drivers' max_deceleration [s]. An invalid state stops at once, on its arrival, not
                           # at the next cycle (cycle_supervisor.h; a link drop: 0-33 ms sooner, README deployment)
behavior_timeout: 1.0      # /trolley/behavior older than this (once received, stamped) -> coordinated stop [s]
require_behavior: false    # true: hold until the first /trolley/behavior arrives
stale_on_both_clocks: false  # true: stale only when also older than the timeout on the wall clock since it arrived
                           # (a producer starved by a faster-than-real-time simulation is not blamed). Off: at 5x
                           # the leader then drove on while the simulator's command timeout stopped a starved
                           # follower (e_p 61 cm, detached; README "Coordinated stop")
# Namespaces of the base drivers' parameters (config/base_driver.yaml, loaded by launch/include/base_driver.launch):
# their linear/angular max_acceleration and max_deceleration are read at start-up; a_max_* and alpha_max_*
# must not exceed them (the driver would clip the planned commands and that robot would lag the other), and
# the coordinated stop stays within them. Absent (driver not launched yet, direct actuation): a warning, and
# only a_max / alpha_max bound the stop.
leader_driver: /leader_base_driver
follower_driver: /follower_base_driver
frame_id: map              # frame of /trolley/state, /trolley/global_path and the published plans

# --- admissible controls U (dyn) --- (paper, narrow space: vmax^L 0.6, vmax^F 0.7 m/s)
v_max_leader: 0.6          # |v^L| <= [m/s]
v_max_follower: 0.7        # |v^F| <= [m/s]
max_reverse_speed: 0.3     # both robots' v >= -max_reverse_speed on the reverse segments of a path (after a cusp;
                           # the planner's allow_reverse) [m/s]; forward segments keep v >= 0. 0: forward only, a path
                           # with cusps is refused. 0.3: half of v_max, the follower leads when backing
w_max_leader: 1.0          # |omega^L| <= [rad/s]
w_max_follower: 1.0        # |omega^F| <= [rad/s]
a_max_leader: 0.8          # |v_{k+1} - v_k| <= a_max dt (first step: a_max / rate from the last command); also the
                           # coordinated stop's deceleration bound; <= both of the leader driver's linear limits [m/s^2]
a_max_follower: 0.8        # [m/s^2]
alpha_max_leader: 2.0      # |omega_{k+1} - omega_k| <= alpha_max dt [rad/s^2]
alpha_max_follower: 2.0    # [rad/s^2]

# --- cost weights (dyn) ---
p_leader: 20.0             # terminal weight P^L_T on |pL_T - pL_ref|^2 (pure pursuit) [1/m^2]
p_follower: 20.0           # terminal weight P^F_T [1/m^2]
q_leader: 20.0             # per-stage weight on |pL_k - pL_ref,k|^2 (references along the path at the planned speed) [1/m^2]
q_follower: 20.0           # [1/m^2]
lambda_r: 20.0             # lambda^r on (r_k^2 - l^2)^2 [1/m^4]
lambda_phi: 1.0            # lambda^phi on (phi^F_k)^2 [1/rad^2]; 1.0 keeps the follower near the stack axis in the
                           # narrow space (0.2 let the bearings overshoot the 45 deg joint limit in simulation)
r_v: 0.05                  # R entries of both robots' v [s^2/m^2]
r_w: 0.3                   # R entries of both robots' omega [s^2/rad^2]; 0.3 damps the steering against the
                           # chassis' velocity lag and estimation noise (0.02 oscillated in simulation)
w_eps: 10000.0             # w on the distance slack eps_k^2 (|r_k - l| <= eps_k) [1/m^2]
w_workspace: 10000.0       # weight on the workspace-corridor slack s_k^2 [1/m^2]
w_bearing: 3000.0          # w_b on d(phi)^2 for both bearings, d = the part beyond bearing_soft_limit [1/rad^2];
                           # not in the paper: keeps the passive joints inside +-45 deg (e.g. a solve from rest
                           # that would turn one robot in place under the stack); 0 turns it off
bearing_soft_limit: 0.61   # phi_s, where the bearing penalty starts (39 deg: above the planner's 35 deg steer limit,
                           # below the 45 deg joint limit) [rad]
w_bearing_hard: 1000000.0  # w_h on d_h(phi)^2, d_h = the part beyond bearing_hard_limit [1/rad^2] (issue 19): a stiff
                           # wall the people terms (w_person) cannot push a bearing through; the plan slows or stops instead.
                           # 0 (off): a person walking into the assembly pushed a bearing to 45.1 deg (test_people), and in
                           # populated_hall_crowd under load the follower reached 45.2 deg while passing and detached
bearing_hard_limit: 0.70   # phi_h, where the stiff wall starts (40 deg: 5 deg inside the 45 deg joint limit) [rad]
w_turn: 20.0               # not in the paper: w_t e^2 per robot and step, e = max(0, |omega| - turn_rate_static -
                           # turn_per_speed v): turning faster than the speed allows (in place) costs [s^2/rad^2]; 0: off
turn_rate_static: 0.2      # omega_0, turn rate free of that cost at rest [rad/s]
turn_per_speed: 1.5        # c, additional free turn rate per unit speed [rad/m]

# --- reference generation along the path (dyn, except projection_window) ---
reference_accel: 0.6       # acceleration / deceleration of the reference speed profile [m/s^2]
speed_margin: 0.97         # reference speed as a fraction of the kinematic limit on the current curvature [-]
max_bearing_rate: 0.8      # not in the paper: the reference speed keeps the bearing rate of following the path's
                           # curvature changes, v (l/2) |dkappa/ds| / (1 + (kappa l/2)^2), below this, so the assembly
                           # slows into the S-bends of the planner's paths (curvature steps) [rad/s]; 0: off
bearing_guard: 0.0         # not in the paper: a command that would turn a bearing beyond this (e.g. 0.70 = 40 deg)
                           # within one period, away from the axis, gets that robot's omega reduced to hold it
                           # (also guards the previous plan applied after a failed solve) [rad]; 0: off. Off:
                           # with 0.70 the narrow space at 5x failed 2 of 2 runs (stop-and-turn), off 3 of 3 passed
latency_compensation: 0.1  # not in the paper: each solve starts from the state predicted this far ahead under the
                           # command being executed, since a command acts only after the CAN/driver transport and the
                           # chassis' velocity lag (0.1 s here) [s]; 0: off (a perfect plant). Off, soak_3_002's tight
                           # bend overshot the passive joints to 45 deg and detached (a closed loop with 0.1 s lag and
                           # 0.1 s delay: 47 deg; with 0.1: 40 deg; test_latency_compensation); restart to change
curvature_window: 0.3      # half-window over which kappa and dkappa/ds are taken for the reference speed [m]
goal_tolerance: 0.05       # reference point this close to the goal (last pose) -> coordinated stop, at goal [m]
projection_window: 1.0     # the path is searched this far ahead of the last progress [m]

# --- workspace constraints X: corridor from /map around the path (dyn: enabled, margin) ---
workspace_enabled: true    # false: no corridor even when /map is available
corridor_search: 2.0       # how far the map is searched each side of the path [m]
clearance_margin: 0.05     # added to the footprint half-widths (robot circumradius, stack half width) [m]

# --- people (issue 19): the tracker's people as predicted soft distance constraints (README "People") ---
# Each person of /trolley/obstacles (CLASS_PERSON, and CLASS_UNKNOWN tracks moving faster than
# unknown_moving_speed) is predicted over the horizon at constant velocity; every body (leader disc, follower
# disc, the stack as a chain of stack_discs discs) keeps |c_b - p_jk| >= r_b + r_j + social_distance +
# inflation_k, softly: the slack is weighted by w_person squared. inflation_k = min(person_k_sigma
# sqrt(lambda_max(P_k)), person_max_inflation), P_k = P0 + t_k^2 Pv + person_process_noise t_k^3 / 3 I.
people_avoidance: false    # false: people are ignored by the NMPC (the behavior selector still yields / stops); on with
                           # the selector's pass_people (sim.launch pass_people:=true sets both; off by default, see fsa.yaml)
social_distance: 0.8       # gap kept between every body disc and every person's circle [m]
max_people: 10             # person slots per stage, the nearest people; fixed so the KKT structure never changes [-]
w_person: 1000.0           # w_p on the people constraints' slack squared [1/m^2]; 1e3 leaves ~2 cm of slack
                           # against the tracking terms; 1e4 doubled the KKT factorisations per solve (inertia
                           # corrections) in nmpc_bench --people 10 (README "People")
person_k_sigma: 1.0        # the keep-out reach grows by k_sigma standard deviations of the predicted position [-]
person_max_inflation: 0.5  # cap of that growth [m]
person_position_sigma: 0.1 # position sigma of a track whose position_covariance is all zero (unknown) [m]
person_velocity_sigma: 0.2 # velocity sigma of a track whose velocity_covariance is all zero (unknown) [m/s]
person_process_noise: 0.05 # white-acceleration noise of the prediction [m^2/s^3]
person_range: 8.0          # people farther than this from the assembly's midpoint are ignored [m]
stack_discs: 3             # discs of the stack chain between the two robot discs [-]
# Walls before people (issue 19): with people in the problem and a corridor from the map, (1) a side of the corridor
# without an obstacle within corridor_search is bounded there (the map was not searched farther), (2) each person's
# reach is capped to the room the corridor leaves beside it (the people terms never ask for more lateral deviation
# than there is; the rest is slowing down or passing closer), floored at radius + person_min_gap, and (3) the corridor
# slack costs w_workspace_linear s_k besides w_workspace s_k^2 (an exact penalty: the people terms' pull stays below
# it, so the corridor acts as a hard constraint). Without them the airport run touched a wall twice while swerving:
# w_workspace s^2 alone lets every person's pull buy some slack. With them: airport seeds 4 and 5 with passing, 0 wall
# contacts (README, "Passing people"); test_people_walls keeps 3.4 cm of the 5 cm margin beside a person
person_min_gap: 0.6        # floor of the capped reach beyond the person's radius [m]; >= the 0.5 m of issue 19's target
w_workspace_linear: 100000.0  # w_l on the corridor slack while people are in the problem [1/m]; 0: off
people_timeout: 0.5        # /trolley/obstacles older than this is ignored (throttled warning; the behavior selector
                           # stops the robots on stale obstacle data) [s]
unknown_moving_speed: 0.3  # a CLASS_UNKNOWN track faster than this is treated as a person [m/s]
cmd_repeat_rate: 90.0      # the last cycle's cmd_vel re-published at this rate between the cycles (0: off) [Hz],
                           # only while the cycles run (up to 1.5 periods after the last): the last command
                           # before a link drop reaches the follower at most 11 ms before it (30 Hz: 33 ms), so
                           # its cmd_vel watchdog fires a nearly fixed time after the drop, with the leader's
                           # stop (README deployment, "the stop's timeline")

# --- failure handling ---
max_consecutive_failures: 5  # failed solves in a row before a coordinated stop (dyn) [-]
# Every stop (hold, goal, state invalid/stale/inconsistent/NaN, behavior stale, solver failures, path
# withdrawn) is the same coordinated stop: each input of the last applied command times one common factor
# that ramps to 0 as fast as the tightest per-input limit allows: a_max / alpha_max with a state, the drivers'
# linear/angular max_deceleration without one (state invalid or stale: the ramp of the drivers' own watchdog).
max_stretch: 0.5           # |r - l| above this: state inconsistent, coordinated stop [m]

# --- Ipopt ---
tol: 1.0e-4                # Ipopt tol [-]
acceptable_tol: 1.0e-2     # Ipopt acceptable_tol: scaled NLP error of an "acceptable" iterate [-]
acceptable_iter: 1         # Ipopt acceptable_iter: the first acceptable iterate ends the solve (0: off);
                           # warm-started solves then take 1 interior-point iteration (README, Benchmark)
acceptable_constr_viol_tol: 1.0e-4  # an acceptable iterate meets every constraint to this [m, rad, m/s, rad/s]
max_iter: 50               # Ipopt max_iter of converged solves (dyn) [-]
real_time_iterations: 1    # 0: solve to tol every cycle; k > 0: warm-started solves stop after k
                           # interior-point iterations (real-time iteration), the iterate is applied
                           # when no constraint is violated by more than real_time_max_violation, else the
                           # previous plan is, and the next cycle continues from the iterate. 1 (deployed):
                           # the end-to-end loop's solves take 3-4 ms instead of 8-9 ms (3 iterations median
                           # under state noise), with the same figures (README, real-time iterations)
real_time_max_violation: 0.01   # [m, rad, m/s, rad/s]; commands are clamped to the bounds anyway
real_time_recovery: true   # (dyn) not in the paper: a truncated iterate beyond real_time_max_violation is iterated on in
                           # the same cycle (to tol, within what is left of max_cpu_time) instead of applying the
                           # previous plan open loop (in the narrow space's S-bend the fallbacks came in runs)
max_cpu_time: 0.025        # wall-clock budget of a warm-started solve, enforced in the TNLP callback (dyn) [s]
cold_start_time: 0.1       # budget of a cold-started solve (first solve, after a stop; the assembly is at rest) [s]
mu_strategy: monotone      # Ipopt mu_strategy of every solve (cold and warm): monotone (one KKT back-solve per
                           # iteration) | adaptive (two; ~30 % slower here)
warm_start: true           # warm start from the previous solution shifted by 1 / (rate dt) stages
warm_start_mu_init: 3.0e-4 # Ipopt mu_init of warm-started solves (cold starts: 0.1); 3e-4: ~93 % of the
                           # warm-started solves end after 1 iteration, none needs more than 2 [-]
