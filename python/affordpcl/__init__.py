"""affordpcl: what is an unknown object for? Affordances from RGB-D point clouds.

The perception core is C++ on PCL (`affordpcl._core`), reached through
`affordpcl.perception`; `affordpcl.sim` renders tabletop scenes in pybullet and
`affordpcl.robot` acts in them.
"""

from .cloud import Cloud, load_cloud, load_rgbd, save_cloud

__version__ = "0.1.0"
__all__ = ["Cloud", "__version__", "load_cloud", "load_rgbd", "save_cloud"]
