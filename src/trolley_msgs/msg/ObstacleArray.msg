# Dynamic obstacles seen around the assembly.
Header header                  # frame_id: map; stamp: time of the LiDAR scan they come from
Obstacle[] obstacles
