# The trolley assembly: loaded once under /trolley/assembly/ (launch/include/assembly.launch).
# Every package reads it from there (trolley_common/assembly.h); none keeps its own copy of l.
# Units REP 103: metres, radians, seconds. Frames REP 105.

# Number of nested trolleys in the stack.
trolley_count: 3

# kappa(N): distance between the two robots' rotation centres l [m] for N = 1, 2, ... trolleys.
# From the paper: 5 trolleys 1.98 m, 8 trolleys 2.56 m, i.e. l = 1.013 + 0.1933 N.
stack_length_table: [1.2063, 1.3996, 1.5929, 1.7862, 1.9795, 2.1728, 2.3661, 2.5594, 2.7527, 2.9460, 3.1393, 3.3326]

# One trolley (urdf/trolley.urdf); the stack's body spans the rotation centres plus the overhangs.
trolley:
  width: 0.56            # [m]
  height: 1.00           # top of the basket [m]
  nesting_pitch: 0.1933  # added stack length per nested trolley [m]

# The stack as a rigid body: extends this far beyond each rotation centre [m] (robots hold the
# front beam and the rear handle, which lie over their chassis).
stack_overhang: 0.10

# Robots (both differential drive; rotation centre = base_link origin = gripper joint).
robot:
  length: 0.60           # chassis footprint along x, centred on base_link [m]
  width: 0.50            # chassis footprint along y [m]
  wheel_radius: 0.085    # [m]
  wheel_separation: 0.42 # [m]

# Reflective marker cylinder on the leader, centred on its rotation centre (urdf/leader.urdf).
marker:
  radius: 0.05           # [m]
  z_min: 1.10            # bottom above the floor [m]
  z_max: 1.50            # top above the floor [m]

# LiDAR mounts (Ouster OS1-like): above the stack so each sees over it; x forward of base_link.
lidar:
  leader:   {x: 0.20, z: 1.30}
  follower: {x: 0.20, z: 1.30}

# Bearing limit of the passive joints: beyond it the stack detaches or breaks [rad] (45 deg).
bearing_limit: 0.7854
# Margin added to the assembly footprint for planning [m].
safety_margin: 0.10
