"""Simulated RGB-D data with ground truth, for developing and testing perception.

Two sources share one camera model (:class:`KinectCamera`) and one layout:

* :mod:`~affordpcl.sim.scene`: pybullet tabletop scenes with real object
  meshes, rendered on the CPU (:func:`default_scene`);
* :mod:`~affordpcl.sim.synthetic`: analytic scenes whose planes and labels are
  known exactly (:func:`synthetic_scene`).

Both give organised clouds in the camera's optical frame, as PCL expects.
"""

from .camera import KinectCamera, RGBDFrame
from .noise import axial_sigma, kinect_depth_noise
from .scene import DEFAULT_OBJECTS, ObjectSpec, TabletopScene, default_scene
from .synthetic import SCENE_NAMES, SyntheticScene, synthetic_scene, unorganized

__all__ = [
    "DEFAULT_OBJECTS",
    "KinectCamera",
    "ObjectSpec",
    "RGBDFrame",
    "SCENE_NAMES",
    "SyntheticScene",
    "TabletopScene",
    "axial_sigma",
    "default_scene",
    "kinect_depth_noise",
    "synthetic_scene",
    "unorganized",
]
