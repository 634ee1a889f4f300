# built by trolley_mapping build_map (scripts/map-from-sim populated_hall, 2026-12-25) from a simulated mapping drive
# 634 key scans, 28 loop closures
image: populated_hall_built.pgm
resolution: 0.05
origin: [0.05, 0.1, 0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary
