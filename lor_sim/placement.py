"""Where the robot's scene places the objects, in numbers that need no MuJoCo: the command
line shows them in its help and :mod:`lor_sim.sim.scene` places the objects with them."""

JITTER = 0.006
"""Half-width (m) of the uniform jitter of each placed object's x and y."""
MAX_JITTER = 0.040
"""The largest jitter: the slots' capture radius (the abstraction's ``slot_radius``).
An object placed farther along x or y from its slot centre is not in its slot."""
TABLE_SLOTS = (2, 6)
"""The sizes of the robot's table, fewest and most slots (``lor_sim.sim.layout``): the game's
one-slot variant has no blocked kick to build."""
