"""affordpcl: what is an unknown object for? Affordances from RGB-D point clouds.

The perception core is C++ on PCL (`affordpcl._core`), reached through
`affordpcl.perception`; `affordpcl.sim` renders tabletop scenes in pybullet and
`affordpcl.robot` acts in them.
"""

from ._lazy import lazy_exports

__version__ = "0.1.0"
# Loaded on first use: the C++ core (PCL's libraries) costs 0.2 s that `affordpcl --help` and
# a refused argument do not need.
_EXPORTS = dict.fromkeys(("Cloud", "load_cloud", "load_rgbd", "save_cloud"), "cloud")
__all__ = ["__version__", *sorted(_EXPORTS)]
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
