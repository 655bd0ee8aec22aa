"""The tabletop layout shared by the pybullet scenes and the analytic scenes.

Both kinds of scene put their table, floor and default camera at the same
place, so a perception result on an analytic scene can be compared with one on
a rendered scene, and so the tests can check one renderer against the other.
All values are in metres, in a world frame with z up and the floor at z = 0.
"""

import numpy as np

#: Height of the table top above the floor. ``table/table.urdf`` of
#: ``pybullet_data`` is a 5 cm slab centred 0.6 m above its origin.
TABLE_TOP_Z = 0.625

#: Extent of the table top along world x and y, centred on the world z axis.
TABLE_SIZE = (1.5, 1.0)

#: Point the default camera looks at: the centre of the table top.
DEFAULT_TARGET = (0.0, 0.0, TABLE_TOP_Z)

#: Distance of the default camera from :data:`DEFAULT_TARGET`.
DEFAULT_DISTANCE = 1.05

#: Angle of the default line of sight below the horizontal, in degrees. Low
#: enough for the floor beyond the far edge of the table to be in view.
DEFAULT_ELEVATION_DEG = 42.0

_elevation = np.radians(DEFAULT_ELEVATION_DEG)

#: Position of the default camera: in front of the table (towards -y),
#: looking along +y and down at :data:`DEFAULT_TARGET`.
DEFAULT_EYE = (
    DEFAULT_TARGET[0],
    DEFAULT_TARGET[1] - DEFAULT_DISTANCE * float(np.cos(_elevation)),
    DEFAULT_TARGET[2] + DEFAULT_DISTANCE * float(np.sin(_elevation)),
)
