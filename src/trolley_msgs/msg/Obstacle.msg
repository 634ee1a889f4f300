# One tracked obstacle (usually a pedestrian), in the frame of the enclosing ObstacleArray (map).
uint8 CLASS_UNKNOWN=0
uint8 CLASS_PERSON=1
uint8 CLASS_STATIC=2

uint32 id                      # track id, stable while the same object is tracked
uint8 classification           # one of CLASS_*
geometry_msgs/Point position   # centre on the ground plane [m] (z = 0)
geometry_msgs/Vector3 velocity # ground-plane velocity [m/s]
float64 radius                 # radius of the enclosing circle [m]
float64 confidence             # track confidence in [0, 1]
float64[4] position_covariance # 2x2 row-major covariance of position [m^2] (all 0: unknown)
float64[4] velocity_covariance # 2x2 row-major covariance of velocity [m^2/s^2] (all 0: unknown)
float64 still_time             # how long the object has stayed (nearly) still [s]; CLASS_STATIC once
                               # it exceeds the detector's static_time and the object is not in the map
