"""The robot's innate actions, with their parameters, run as joint-space motions.

Every action acts on what perception saw of its target (the object's points
in the world frame, :class:`Target`), never on the simulator's ground truth:

* ``poke``: the closed fingertips strike the object's side at ``speed``
  along ``direction`` and come straight back: a short stroke
  (:data:`POKE_DEPTH` past the first contact) that hands the object an
  impulse and lets it roll or slide on its own;
* ``push``: the same approach, but a slow stroke that keeps contact for
  ``distance`` metres;
* ``grasp``: the open gripper comes down from above over the point at
  fraction ``pos`` along the object's principal axis (0 at the end with the
  smaller world x, 1 at the other), its fingers across the axis, stops on
  contact, closes and lifts; the finger distance then says whether it holds
  something;
* ``open_gripper`` / ``close_gripper``: the fingers, from half open;
* ``noAction``: the arm stays home while time passes.

Approaches come from above (a via point 15 cm over the start of the stroke),
so the arm never sweeps through the objects or the table.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as p

from .arm import DOWN, HOME, MAX_FINGER_OPENING, MotionReport

ACTIONS = ("poke", "push", "grasp", "open_gripper", "close_gripper", "noAction")

#: Metres the fingertips go on after touching the object. A tap: the object
#: takes an impulse and the hand withdraws, so a heavier object (a loaded cart)
#: leaves slower, as in paper 2; a longer follow-through would carry every
#: object along at the hand's speed whatever its mass.
POKE_DEPTH = 0.003
_POKE_REACH = 0.10  # m past the near face where a poke that touched nothing ends
_STANDOFF = 0.04  # m between the fingertips and the object before a stroke
_ABOVE = 0.15  # m of the via point above the stroke's start
_STRIKE_HEIGHT = 0.03  # m above the table: poke and push aim at most this high ...
_MIN_STRIKE_HEIGHT = 0.015  # m ... and at least this high
_APPROACH_SPEED = 0.25  # m/s
_DESCENT_SPEED = 0.1  # m/s for the guarded descent of a grasp
_CONTACT_FORCE = 2.0  # N that stops a guarded descent
_LIFT = 0.08  # m a grasp lifts the object
_IDLE_STEPS = 240  # physics steps (1 s) of noAction
# The Panda's hand about the tool point at the end of a grasp's descent (its links' bounding
# boxes, measured in pybullet): the palm spans this far along the grasp's heading and across
# it, from this height above the tool point up; the fingers this far across.
_PALM_ALONG, _PALM_ACROSS, _PALM_LOW = 0.036, 0.108, 0.035
_FINGER_ACROSS = 0.05
_CLEARANCE = 0.01  # m kept between the hand and what is seen around a grasp


@dataclass(frozen=True)
class Action:
    """An action and its parameters (those an action does not use are NaN).

    Parameters
    ----------
    name : str
        One of :data:`ACTIONS`.
    direction : float
        Poke/push heading in the table plane, radians from the world +x axis.
    speed : float
        Poke/push tool speed, m/s.
    distance : float
        Push stroke length, metres.
    pos : float
        Grasp position along the principal axis, fraction in [0, 1].
    """

    name: str
    direction: float = float("nan")
    speed: float = float("nan")
    distance: float = float("nan")
    pos: float = float("nan")

    def __post_init__(self):
        if self.name not in ACTIONS:
            raise ValueError(f"action must be one of {ACTIONS}, got {self.name!r}")
        if self.name in ("poke", "push") and not (self.speed > 0 and np.isfinite(self.direction)):
            raise ValueError(
                f"{self.name} needs a finite direction and a speed > 0 m/s, "
                f"got direction={self.direction}, speed={self.speed}"
            )
        if self.name == "push" and not self.distance > 0:
            raise ValueError(f"push needs a stroke distance > 0 m, got {self.distance}")
        if self.name == "grasp" and not 0 <= self.pos <= 1:
            raise ValueError(f"grasp needs pos in [0, 1], got {self.pos}")


@dataclass(frozen=True)
class Target:
    """What perception knows of the object to act on.

    Parameters
    ----------
    points : numpy.ndarray, shape (N, 3)
        The object's points in the world frame, metres.
    axis : numpy.ndarray, shape (3,)
        Its principal (major) axis, world frame.
    table_z : float
        Height of the supporting table top, metres.
    """

    points: np.ndarray
    axis: np.ndarray
    table_z: float

    @property
    def centroid(self) -> np.ndarray:
        return self.points.mean(axis=0)


@dataclass(frozen=True)
class Outcome:
    """The proprioceptive side of an action's effect.

    Attributes
    ----------
    force : float
        Largest normal contact force on the hand and fingers during the action, N.
    gripper_dist : float
        Finger distance at the end of the action, metres.
    motion : MotionReport
    """

    force: float
    gripper_dist: float
    motion: MotionReport


def execute(robot, action: Action, target: Target, watch) -> Outcome:
    """Run ``action`` on ``target`` with ``robot`` (a :class:`~affordpcl.robot.arm.Panda`).

    Parameters
    ----------
    watch : sequence of int
        Bodies whose contact force with the hand counts as the action's force.

    Returns
    -------
    Outcome
        Measured before the arm goes home.
    """
    run = {
        "poke": _stroke,
        "push": _stroke,
        "grasp": _grasp,
        "open_gripper": _gripper,
        "close_gripper": _gripper,
        "noAction": _idle,
    }[action.name]
    motion = run(robot, action, target, tuple(watch))
    outcome = Outcome(motion.max_force, robot.finger_distance(), motion)
    robot.set_gripper(MAX_FINGER_OPENING, steps=60)  # let go of whatever it holds
    home = robot.move_joints(HOME, watch=watch)
    return Outcome(max(outcome.force, home.max_force), outcome.gripper_dist, motion.merge(home))


def _down(yaw: float) -> np.ndarray:
    return np.array(p.getQuaternionFromEuler((DOWN[0], DOWN[1], yaw)))


def _via_above(robot, point, orientation, watch) -> MotionReport:
    """Go to ``_ABOVE`` over ``point`` in joint space, then straight down to it."""
    above = point + (0, 0, _ABOVE)
    report = robot.move_joints(robot.inverse_kinematics(above, orientation), watch=watch)
    return report.merge(
        robot.move_line(point, speed=_APPROACH_SPEED, orientation=orientation, watch=watch)
    )


def _stroke(robot, action, target, watch) -> MotionReport:
    heading = np.array([np.cos(action.direction), np.sin(action.direction), 0.0])
    centroid = target.centroid
    near_face = np.min((target.points - centroid) @ heading)
    height = target.table_z + np.clip(
        (target.points[:, 2].max() - target.table_z) / 2, _MIN_STRIKE_HEIGHT, _STRIKE_HEIGHT
    )
    start = centroid + heading * (near_face - _STANDOFF)
    start[2] = height
    # A poke strikes until POKE_DEPTH past the first contact (at most 10 cm
    # past the seen near face); a push keeps going for its distance.
    poke = action.name == "poke"
    end = start + heading * (_STANDOFF + (_POKE_REACH if poke else action.distance))
    # Fingers side by side across the stroke: the hand's thin side leads, so
    # that its palm (5 cm above the fingertips) stays clear of a stack's top.
    orientation = _down(action.direction)
    report = robot.set_gripper(0.0, steps=60)
    report = report.merge(_via_above(robot, start, orientation, watch))
    report = report.merge(
        robot.move_line(
            end,
            speed=action.speed,
            orientation=orientation,
            watch=watch,
            follow_through=POKE_DEPTH if poke else None,
        )
    )
    back = start.copy()
    back[2] += _ABOVE
    end = robot.tool_pose()[0]
    return report.merge(
        robot.move_line(
            end - heading * 0.02, speed=_APPROACH_SPEED, orientation=orientation, watch=watch
        )
    ).merge(robot.move_line(back, speed=_APPROACH_SPEED, orientation=orientation, watch=watch))


def grasp_point(target: Target, pos: float) -> tuple[np.ndarray, float]:
    """The point at fraction ``pos`` along the target's major axis, and the axis heading.

    Returns
    -------
    point : numpy.ndarray, shape (3,)
        On the axis through the centroid, at the height of the object's top
        there (metres, world frame).
    heading : float
        Radians of the axis in the table plane, turned to point towards +x.
    """
    axis = np.array([target.axis[0], target.axis[1], 0.0])
    if np.linalg.norm(axis) < 1e-6:  # upright object: any horizontal heading
        axis = np.array([1.0, 0.0, 0.0])
    axis /= np.linalg.norm(axis)
    if axis[0] < 0 or (abs(axis[0]) < 1e-9 and axis[1] < 0):
        axis = -axis
    along = (target.points - target.centroid) @ axis
    offset = along.min() + pos * (along.max() - along.min())
    point = target.centroid + axis * offset
    nearby = np.abs(along - offset) < 0.015
    point[2] = target.points[nearby, 2].max() if nearby.any() else target.points[:, 2].max()
    return point, float(np.arctan2(axis[1], axis[0]))


def clear_grasp_position(
    target: Target, preferred: float, obstacles, *, min_height: float = 0.0
) -> float:
    """The grasp position along ``target`` nearest ``preferred`` at which the hand, down at
    the end of its descent, keeps clear of ``obstacles``; ``preferred`` if none does.

    ``obstacles`` are seen points of everything but the target, world frame, shape (n, 3);
    those within a clearance of the table are the table. Positions are tried every 5 % of
    the target's length.
    """
    obstacles = np.asarray(obstacles, dtype=np.float64)
    if obstacles.ndim != 2 or obstacles.shape[1] != 3:
        raise ValueError(f"obstacles must be an (n, 3) array of points, got {obstacles.shape}")
    obstacles = obstacles[obstacles[:, 2] > target.table_z + _CLEARANCE]  # NaN: not kept
    positions = sorted(np.linspace(0.1, 0.9, 17), key=lambda pos: abs(pos - preferred))
    for pos in [preferred, *positions]:
        if _hand_clear(target, float(pos), obstacles, min_height):
            return float(pos)
    return preferred


def _hand_clear(target, pos, obstacles, min_height) -> bool:
    top, heading = grasp_point(target, pos)
    offset = obstacles - _grasp_bottom(top, target, min_height)
    along = offset[:, 0] * np.cos(heading) + offset[:, 1] * np.sin(heading)
    across = np.abs(offset[:, 1] * np.cos(heading) - offset[:, 0] * np.sin(heading))
    near = np.abs(along) < _PALM_ALONG + _CLEARANCE
    palm = (across < _PALM_ACROSS + _CLEARANCE) & (offset[:, 2] > _PALM_LOW - _CLEARANCE)
    fingers = across < _FINGER_ACROSS + _CLEARANCE  # down to the table
    return not (near & (palm | fingers)).any()


def _grasp_bottom(top, target, min_height) -> np.ndarray:
    """Where the tool point ends a grasp's descent: 2 cm below the top (or to the table)."""
    bottom = top - (0, 0, min(0.02, (top[2] - target.table_z) / 2))
    bottom[2] = max(bottom[2], target.table_z + min_height)
    return bottom


def pick(robot, target: Target, pos: float = 0.5, watch=()) -> MotionReport:
    """Grasp ``target`` as the ``grasp`` action does, and keep holding it, lifted.

    For tasks that carry the object on (:mod:`~affordpcl.robot.tasks`):
    :func:`execute` lets go and goes home after its actions.

    Returns
    -------
    MotionReport
        Of the whole grasp; ``robot.finger_distance()`` then tells whether it holds something.
    """
    return _grasp(robot, Action("grasp", pos=pos), target, tuple(watch))


def _grasp(robot, action, target, watch) -> MotionReport:
    top, heading = grasp_point(target, action.pos)
    orientation = _down(heading)  # the fingers close across the axis
    bottom = _grasp_bottom(top, target, robot.min_height)
    report = robot.set_gripper(MAX_FINGER_OPENING, steps=60)
    above = top + (0, 0, _ABOVE)
    report = report.merge(
        robot.move_joints(robot.inverse_kinematics(above, orientation), watch=watch)
    )
    report = report.merge(
        robot.move_line(
            bottom,
            speed=_DESCENT_SPEED,
            orientation=orientation,
            watch=watch,
            stop_force=_CONTACT_FORCE,
        )
    )
    report = report.merge(robot.set_gripper(0.0, watch=watch, steps=150))
    lifted = robot.tool_pose()[0] + (0, 0, _LIFT)
    return report.merge(
        robot.move_line(lifted, speed=_DESCENT_SPEED, orientation=orientation, watch=watch)
    )


def _gripper(robot, action, target, watch) -> MotionReport:
    opening = MAX_FINGER_OPENING if action.name == "open_gripper" else 0.0
    return robot.set_gripper(opening, watch=watch)


def _idle(robot, action, target, watch) -> MotionReport:
    return robot.set_gripper(robot.finger_distance(), watch=watch, steps=_IDLE_STEPS)
