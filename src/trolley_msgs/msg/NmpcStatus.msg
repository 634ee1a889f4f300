# Status of one NMPC cycle.
Header header                  # stamp: time of the state the cycle solved from
time cycle_time                # when this cycle was due (its timer's expected time; sim time under /use_sim_time)
float64 period                 # control period: the next cycle starts at cycle_time + period [s]
float64 solve_ms               # wall-clock time spent in Ipopt [ms]
int32 iterations               # Ipopt iterations
int32 ipopt_status             # Ipopt ApplicationReturnStatus (0 = Solve_Succeeded)
string ipopt_status_text       # readable form of ipopt_status
float64 cost                   # objective value at the solution [-]
float64 max_slack              # max over the horizon of the distance slack eps_k and workspace slacks [m]
bool fallback                  # true: this cycle applied the previous plan (solver failed or timed out)
uint32 consecutive_failures    # solver failures in a row
bool stopping                  # true: a coordinated stop is being executed (hold or failures)
float64 tracking_error         # distance of the reference point to the path [m]
float64 e_p                    # r - l at the current state [m]
float64 speed_scale            # speed scale applied in this cycle [-]
string message                 # reason when not a normal cycle
uint32 people                  # people in this cycle's NMPC problem: the nearest max_people person tracks of
                               # /trolley/obstacles (0: none, stale, or people_avoidance off)
float64 min_person_clearance   # smallest gap between a body disc (robots, stack chain) and a person's circle at
                               # the cycle's state, over every usable person track [m]; inf: no person
