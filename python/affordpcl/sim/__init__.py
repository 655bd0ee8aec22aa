"""Simulated RGB-D data with ground truth, for developing and testing perception.

Two sources share one camera model (:class:`KinectCamera`) and one layout:

* :mod:`~affordpcl.sim.scene`: pybullet tabletop scenes with real object
  meshes, rendered on the CPU (:func:`default_scene`);
* :mod:`~affordpcl.sim.synthetic`: analytic scenes whose planes and labels are
  known exactly (:func:`synthetic_scene`);
* :mod:`~affordpcl.sim.rasterizer`: meshes rendered by the C++ z-buffer
  (:func:`render_meshes`), for training views of single objects.

All give organised clouds in the camera's optical frame, as PCL expects.

The robot harness of paper 2 (:func:`explore`) runs a Franka Panda at the
table (:mod:`~affordpcl.sim.workcell`, :mod:`~affordpcl.sim.robot`), acts on
objects (:mod:`~affordpcl.sim.objects`, :mod:`~affordpcl.sim.actions`),
detects effects through the perception core (:mod:`~affordpcl.sim.tracking`,
:mod:`~affordpcl.sim.effects`) and logs every interaction
(:func:`write_log`, :func:`read_log`).
"""

from .camera import KinectCamera, RGBDFrame
from .explore import explore
from .log import read_log, write_log
from .noise import axial_sigma, kinect_depth_noise
from .rasterizer import MeshPart, render_meshes
from .scenarios import SCENARIOS
from .scene import DEFAULT_OBJECTS, ObjectSpec, TabletopScene, default_scene
from .synthetic import SCENE_NAMES, SyntheticScene, synthetic_scene, unorganized

__all__ = [
    "DEFAULT_OBJECTS",
    "KinectCamera",
    "MeshPart",
    "ObjectSpec",
    "RGBDFrame",
    "SCENARIOS",
    "SCENE_NAMES",
    "SyntheticScene",
    "TabletopScene",
    "axial_sigma",
    "default_scene",
    "explore",
    "kinect_depth_noise",
    "read_log",
    "render_meshes",
    "synthetic_scene",
    "unorganized",
    "write_log",
]
