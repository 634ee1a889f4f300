# Fixed benchmark / validation cases of planner_bench and test_maps_validator.
# Poses of the assembly reference point (x [m], y [m], yaw [rad]) in the map frame, from
# maps/README.md's recommended start and goal of each map, except that the airport start is moved
# west along the entrance aisle from x = 60 to x = 30 so that the path is >= 150 m (the issue's
# airport target; from x = 60 the planner finds ~135 m). Maps: <workspace>/maps/<map>.yaml.
cases:
  - {name: narrow_space_5,     map: narrow_space,     trolleys: 5, start: [2.5, 2.2, 0.0],  goal: [25.5, 2.2, 0.0]}
  - {name: narrow_space_8,     map: narrow_space,     trolleys: 8, start: [2.5, 2.2, 0.0],  goal: [25.5, 2.2, 0.0]}
  - {name: populated_hall_5,   map: populated_hall,   trolleys: 5, start: [3.0, 3.5, 0.0],  goal: [25.5, 16.5, 0.0]}
  - {name: populated_hall_8,   map: populated_hall,   trolleys: 8, start: [3.0, 3.5, 0.0],  goal: [25.5, 16.5, 0.0]}
  - {name: airport_terminal_5, map: airport_terminal, trolleys: 5, start: [30.0, 3.5, 0.0], goal: [110.0, 54.0, 1.5708]}
  - {name: airport_terminal_8, map: airport_terminal, trolleys: 8, start: [30.0, 3.5, 0.0], goal: [110.0, 54.0, 1.5708]}
