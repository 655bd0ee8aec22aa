"""Kitchen tasks on the Panda harness: "put the cube into the container".

The execution side of paper 1's object replacement (section 4.6): perception
and the planner choose, among the objects of a kitchen scene
(:mod:`affordpcl.robot.kitchen`), one to serve as the missing container; the
robot then carries on with it. A :class:`KitchenWorkcell` is the work cell
with the kitchen's objects on its table. :func:`put_into` picks up a cube,
carries it above the chosen container (a body, or what perception saw of it:
a :class:`ContainerTarget`), lowers it to just above the rim and lets go.
:func:`containment` then judges from the simulator's ground truth whether the
cube came to rest in the container.

The arm moves along straight Cartesian lines at a carrying height above
every object of the kitchen (their tops from the layout), so that it sweeps
over them; the kitchen's bodies are forbidden to the arm like the table: a
touch stops the motion and is reported.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pybullet as p

from ..sim.camera import KinectCamera
from ..sim.layout import DEFAULT_EYE, DEFAULT_TARGET, TABLE_TOP_Z
from .actions import Target, clear_grasp_position, pick
from .arm import HOME, MAX_FINGER_OPENING, MotionReport
from .footprints import footprint_polygon, inside_polygon, polygon_distance
from .kitchen import CONCAVE_MARGIN, KitchenLayout, Placement
from .objects import ObjectModel, Part
from .workcell import Workcell

#: ``((x_min, x_max), (y_min, y_max))``, metres: where the cube's centre is put
#: down; the hand reaches it from above with a few millimetres of IK error at most.
CUBE_REGION = ((-0.42, 0.0), (-0.30, 0.30))
#: Edge of the default cube, metres: the gripper opens to 8 cm.
CUBE_SIZE = 0.04

#: Fraction of the seen height, from the top, whose points give the opening's centre.
_SEEN_RIM_BAND = 0.15
_CUBE_MASS = 0.05  # kg
_CUBE_RGBA = (0.95, 0.5, 0.05, 1.0)
# Metres kept free around the cube's corners as the hand comes down on it: for the
# open fingers; for the whole hand (20 cm across) from objects taller than its palm
# then is; for the forearm, which passes 10-20 cm from the hand and 20-30 cm above
# the table, from objects taller than that.
_FINGER_ROOM, _HAND_ROOM, _FOREARM_ROOM = 0.05, 0.12, 0.21
_PALM_HEIGHT, _FOREARM_HEIGHT = 0.06, 0.18  # m above the table, grasping a 4 cm cube (less
# the collision margin of static objects and some slack)
_HELD = 0.01  # m: fingers further apart than this after closing hold the cube
_CARRY_CLEARANCE = 0.05  # m between the held cube's bottom and the tallest object top
_DROP_HEIGHT = 0.03  # m between the held cube's bottom and the rim at release
_SPEED = 0.25  # m/s of the descent to the rim
_RELEASE_STEPS = 90
_ON_TABLE = 0.001  # m: a cube this close to the table touches it
# A cube bottom this far under the top is in the container, not on a lid inside
# its lip (a can's is 2-3 mm): metres, or this fraction of a flat container's height.
_UNDER_RIM, _UNDER_RIM_FRACTION = 0.008, 0.3
_RIM_BAND = 0.1  # top fraction of a container's height whose vertices ring its opening
# At rest: staying within this of its mean position over a window of the
# simulation. On pybullet's concave meshes a resting cube's velocity flickers at
# ~1 cm/s, one wedged in a narrow cup rattles by a millimetre and one on a
# pitcher's floor bounces by 2 mm, while none goes anywhere: rest is judged by
# where the cube stays, not by its velocity (one sliding off at 1 cm/s leaves).
_REST_RADIUS = 0.004  # m ...
_REST_WINDOW, _REST_SAMPLE = 120, 12  # ... over 0.5 s, seen every 50 ms (physics steps)
_MAX_WAIT_STEPS = 1200  # 5 s


@dataclass(frozen=True)
class Cube:
    """A cube on the table: its body and edge length (metres)."""

    body: int
    size: float


@dataclass(frozen=True, eq=False)  # numpy fields: compared by identity
class ContainerTarget:
    """What the robot is told of the container: where it is and how big.

    Parameters
    ----------
    centroid : array_like, shape (3,)
        World frame, metres; the cube is released above its xy.
    extent : array_like, shape (3,)
        Axis-aligned size, metres.
    top_z : float, optional
        Height of the rim, metres; default ``centroid[2] + extent[2] / 2``
        (right when the centroid is the bounds' centre).
    footprint : array_like, shape (M, 2), optional
        Convex outline on the table, counter-clockwise; default the rectangle
        of ``centroid`` and ``extent``.
    """

    centroid: np.ndarray
    extent: np.ndarray
    top_z: float | None = None
    footprint: np.ndarray | None = None

    def __post_init__(self):
        centroid = np.asarray(self.centroid, dtype=np.float64).reshape(3)
        extent = np.asarray(self.extent, dtype=np.float64).reshape(3)
        if not (np.isfinite(centroid).all() and np.isfinite(extent).all() and np.all(extent >= 0)):
            raise ValueError(f"need a finite centroid and extent >= 0, got {centroid}, {extent}")
        object.__setattr__(self, "centroid", centroid)
        object.__setattr__(self, "extent", extent)
        if self.top_z is None:
            object.__setattr__(self, "top_z", float(centroid[2] + extent[2] / 2))
        if self.footprint is None:
            half = extent[:2] / 2
            corners = centroid[:2] + half * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]])
            object.__setattr__(self, "footprint", corners)

    @classmethod
    def from_points(cls, points) -> ContainerTarget:
        """The target as perception gives it: the bounds and outline of the seen points, the
        release point over the mean of those in the top `_SEEN_RIM_BAND` of their height.

        The mean of all seen points lies towards the camera (one side of the walls is
        seen) and towards a handle; the points near the top are the rim, the far wall's
        inside and the near wall's edge, whose mean is the opening's centre (docs/decisions.md,
        "The cube is released over the seen rim").

        Parameters
        ----------
        points : array_like, shape (N >= 3, 3)
            The container's points, world frame, metres (NaNs are dropped).
        """
        points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        points = points[np.isfinite(points).all(axis=1)]
        if len(points) < 3:
            raise ValueError(f"need at least 3 finite points, got {len(points)}")
        low, high = points.min(axis=0), points.max(axis=0)
        rim = points[points[:, 2] >= high[2] - _SEEN_RIM_BAND * (high[2] - low[2])]
        centre = np.array([*rim[:, :2].mean(axis=0), points[:, 2].mean()])
        return cls(centre, high - low, float(high[2]), footprint_polygon(points[:, :2]))


@dataclass(frozen=True, eq=False)  # numpy fields: compared by identity
class Containment:
    """Ground truth on where the cube ended up, relative to a container.

    Attributes
    ----------
    at_rest : bool
        The cube stays within 4 mm of where it is over the next 0.5 s.
    in_footprint : bool
        Its centre is over the container's convex footprint.
    above_table : bool
        It touches no part of the table (it stands on something else). Heights
        alone cannot tell: a plastic cup's floor is 1.5 mm thick.
    below_rim : bool
        Its lowest corner is below the container's top (by 8 mm, or 30 % of the
        container's height if less, less the collision margin of static
        containers): it is in it, not on a lid.
    position : numpy.ndarray, shape (3,)
        The cube's centre, world frame, metres.
    bottom : float
        Height of its lowest corner, metres.
    """

    at_rest: bool
    in_footprint: bool
    above_table: bool
    below_rim: bool
    position: np.ndarray
    bottom: float

    @property
    def success(self) -> bool:
        """The cube rests in the container: all four conditions."""
        return self.at_rest and self.in_footprint and self.above_table and self.below_rim


@dataclass(frozen=True)
class TaskResult:
    """The outcome of :func:`put_into`.

    Attributes
    ----------
    success : bool or None
        ``containment.success``; None when no ground-truth container was known.
    grasped : bool
        Whether the gripper held the cube after picking it up.
    collided : bool
        Whether the arm touched the table or a kitchen object (the motion then stopped).
    containment : Containment or None
    motion : MotionReport
        Of the whole task.
    container : int or None
        The body the cube was judged against.
    """

    success: bool | None
    grasped: bool
    collided: bool
    containment: Containment | None
    motion: MotionReport
    container: int | None


class KitchenWorkcell(Workcell):
    """The work cell with a kitchen layout's objects on the table, rebuilt by every :meth:`clear`.

    Parameters
    ----------
    layout : KitchenLayout
        Its objects keep the poses they have in a :class:`~affordpcl.robot.kitchen.KitchenScene`
        of the same layout, so what perception saw there holds here.
    camera : KinectCamera, optional
        Default 320 x 240, as :class:`Workcell`.
    fixed : bool, default True
        Static, hollow kitchen objects (see :mod:`affordpcl.robot.kitchen`).
    movable : sequence of str
        Corpus ids of kitchen objects the robot will pick up (a tool): light
        dynamic bodies, not forbidden to the arm.
    eye, target : array_like, shape (3,)

    Attributes
    ----------
    kitchen : dict of int to Placement
        Body id to the object's ground truth.
    objects : dict of int to str
        Every placed body's name: the kitchen's corpus ids, then e.g. the cube.
    """

    def __init__(
        self,
        layout: KitchenLayout,
        camera: KinectCamera | None = None,
        *,
        fixed: bool = True,
        movable: Sequence[str] = (),
        eye=DEFAULT_EYE,
        target=DEFAULT_TARGET,
    ):
        self.layout, self.fixed, self.movable = layout, bool(fixed), tuple(movable)
        super().__init__(camera, eye=eye, target=target)

    def clear(self) -> None:
        """The table with the kitchen's objects, the arm at home; nothing else."""
        super().clear()
        self.kitchen: dict[int, Placement] = self.layout.spawn(
            self.client, fixed=self.fixed, movable=self.movable
        )
        self.objects.update((body, placement.object_id) for body, placement in self.kitchen.items())
        # A touch of a kitchen object stops the arm as a touch of the table does.
        self.robot.forbidden = (
            self.table,
            *(
                body
                for body, placement in self.kitchen.items()
                if placement.object_id not in self.movable
            ),
        )
        if not self.fixed or self.movable:
            self.settle()

    def body_of(self, object_id: str) -> int:
        """The body id of the kitchen object with corpus id ``object_id``."""
        for body, placement in self.kitchen.items():
            if placement.object_id == object_id:
                return body
        raise KeyError(f"no kitchen object {object_id!r} (have {sorted(self.objects.values())})")

    def bounds(self, body: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Ground truth of a kitchen body now: footprint (M, 2), low and high bounds (3,)."""
        return self.kitchen[body].bounds_at(*self.pose(body))

    def tallest(self) -> float:
        """Height of the highest top of the kitchen's obstacles now (not the movable
        objects, which the robot may be holding up), metres; the table top if none."""
        return max(
            (
                self.bounds(body)[2][2]
                for body, placement in self.kitchen.items()
                if placement.object_id not in self.movable
            ),
            default=TABLE_TOP_Z,
        )


def cube_clearance(height: float, size: float = CUBE_SIZE) -> float:
    """Metres an object ``height`` tall must keep from the cube's centre, for the arm to grasp it.

    Room for the open fingers; for the whole hand from objects taller than its
    palm at the grasp; for the forearm from objects taller than it passes there.
    """
    room = _FINGER_ROOM
    if height > _PALM_HEIGHT + (size - CUBE_SIZE):
        room = _HAND_ROOM
    if height > _FOREARM_HEIGHT + (size - CUBE_SIZE):
        room = _FOREARM_ROOM
    return size / np.sqrt(2) + room


#: ``keep_free`` for :func:`~affordpcl.robot.kitchen.kitchen_layout`: a spot for the
#: default cube, with :func:`cube_clearance` around it.
CUBE_ROOM = (CUBE_REGION, cube_clearance)


def cube_model(size: float = CUBE_SIZE) -> ObjectModel:
    """A light, grippy cube of edge ``size`` metres."""
    return ObjectModel(
        "cube", (Part("box", (size,) * 3, _CUBE_MASS, _CUBE_RGBA),), lateral_friction=0.8
    )


def place_cube(
    workcell: KitchenWorkcell, rng, *, size: float = CUBE_SIZE, region=CUBE_REGION
) -> Cube:
    """Put a cube down at a free, seeded spot of ``region`` among the kitchen's objects.

    The spot is the layout's ``free_xy`` if it kept one clear (``keep_free=CUBE_ROOM``);
    otherwise a point drawn in ``region`` with :func:`cube_clearance` from every
    object (room for the fingers, the hand or the forearm, by the object's height).

    Parameters
    ----------
    workcell : KitchenWorkcell
    rng : numpy.random.Generator or int
        Draws the spot (unless the layout kept one) and the heading (within +-45 degrees).
    size : float, default CUBE_SIZE
    region : ((float, float), (float, float)), default CUBE_REGION

    Returns
    -------
    Cube
        Settled on the table.

    Raises
    ------
    RuntimeError
        If the layout kept no spot and none is free.
    """
    rng = np.random.default_rng(rng)
    xy = workcell.layout.free_xy
    if xy is None:
        xy = workcell.layout.free_spot(
            lambda placement: cube_clearance(placement.top_z - TABLE_TOP_Z, size),
            rng,
            region=region,
        )
    body = workcell.place(cube_model(size), xy, float(rng.uniform(-np.pi / 4, np.pi / 4)))
    workcell.objects[body] = "cube"
    workcell.settle()
    return Cube(body, float(size))


def container_target(workcell: KitchenWorkcell, body: int) -> ContainerTarget:
    """The ground-truth target of a kitchen body: over its opening, its extent and footprint.

    The target point's xy is the centre of the opening: the mean of the mesh's
    vertices in the top tenth of its height (its rim), which a handle or a long
    side does not pull off the way it pulls the bounds' centre; its z is the
    bounds' centre.
    """
    footprint, low, high = workcell.bounds(body)
    points = _mesh_points(workcell, body)
    rim = points[points[:, 2] >= high[2] - _RIM_BAND * (high[2] - low[2])]
    centre = np.array([*rim[:, :2].mean(axis=0), (low[2] + high[2]) / 2])
    return ContainerTarget(centre, high - low, float(high[2]), footprint)


def put_into(
    workcell: KitchenWorkcell, cube: Cube, container, *, truth: int | None = None
) -> TaskResult:
    """Pick up ``cube``, carry it above ``container``, let it drop in, and judge the result.

    Parameters
    ----------
    workcell : KitchenWorkcell
    cube : Cube
    container : int or ContainerTarget
        A kitchen body (ground truth), or what perception saw of the chosen object.
    truth : int, optional
        The kitchen body the cube is judged against; default ``container`` if it
        is a body, else the kitchen body whose footprint holds the target's
        centroid (or is nearest to it).

    Returns
    -------
    TaskResult
        With the arm at home and the cube at rest (or after 5 s).
    """
    if isinstance(container, (int, np.integer)):
        truth = int(container) if truth is None else truth
        container = container_target(workcell, int(container))
    elif truth is None:
        truth = _body_under(workcell, container.centroid[:2])
    robot, watch = workcell.robot, (cube.body,)
    motion = pick(robot, _cube_target(workcell, cube), 0.5, watch)
    grasped = robot.finger_distance() > _HELD
    if grasped and not motion.touched_forbidden:
        motion = motion.merge(_carry_and_release(workcell, cube, container, watch))
    collided = motion.touched_forbidden
    robot.set_gripper(MAX_FINGER_OPENING, steps=_RELEASE_STEPS)
    motion = motion.merge(robot.move_joints(HOME, watch=watch))
    wait_for_rest(workcell, cube)
    check = None if truth is None else containment(workcell, cube, truth)
    return TaskResult(
        None if check is None else check.success,
        bool(grasped),
        bool(collided or motion.touched_forbidden),
        check,
        motion,
        truth,
    )


def _carry_and_release(workcell, cube, container, watch) -> MotionReport:
    """From the lift of a grasp: up to the carrying height, over, down to the rim, let go."""
    robot = workcell.robot
    tool, orientation = robot.tool_pose()
    hang = tool[2] - _cube_bottom(workcell, cube)  # tool point above the held cube's bottom
    carry_z = max(workcell.tallest(), container.top_z) + hang + _CARRY_CLEARANCE
    release_z = container.top_z + hang + _DROP_HEIGHT
    carry_z = max(carry_z, tool[2])
    above = np.array([*container.centroid[:2], carry_z])

    def joint_move(point):
        return lambda: robot.move_joints(robot.inverse_kinematics(point, orientation), watch=watch)

    # Only the descent to the rim follows a straight line (an IK solution per
    # physics step); up, over and up again go in joint space at the carrying
    # height, which the hand's small sideways drift there cannot bring near anything.
    moves = [
        joint_move((*tool[:2], carry_z)),
        joint_move(above),
        lambda: robot.move_line(
            (*above[:2], release_z), speed=_SPEED, orientation=orientation, watch=watch
        ),
        lambda: robot.set_gripper(MAX_FINGER_OPENING, steps=_RELEASE_STEPS),
        joint_move(above),
    ]
    report = MotionReport()
    for move in moves:
        report = report.merge(move())
        if report.touched_forbidden:
            break
    return report


def containment(workcell: KitchenWorkcell, cube: Cube, container: int) -> Containment:
    """Judge from the simulator where ``cube`` is relative to the kitchen body ``container``.

    Parameters
    ----------
    workcell : KitchenWorkcell
    cube : Cube
    container : int
        A kitchen body id.

    Returns
    -------
    Containment
        Whether the cube is at rest is seen over 0.5 s of simulation, which this steps.
    """
    at_rest = _still(workcell, cube)
    footprint, low, high = workcell.bounds(container)
    position, _ = workcell.pose(cube.body)
    bottom = _cube_bottom(workcell, cube)
    # A static container's surfaces collide CONCAVE_MARGIN above where they are seen.
    margin = (
        CONCAVE_MARGIN
        if workcell.fixed and workcell.kitchen[container].object_id not in workcell.movable
        else 0.0
    )
    under = min(_UNDER_RIM, _UNDER_RIM_FRACTION * (high[2] - low[2])) - margin
    # Convex against convex (the cube, the table's box): closest points are exact.
    on_table = bool(
        p.getClosestPoints(cube.body, workcell.table, _ON_TABLE, physicsClientId=workcell.client)
    )
    return Containment(
        at_rest,
        inside_polygon(position[:2], footprint),
        not on_table,
        bool(bottom < high[2] - under),
        position,
        bottom,
    )


def container_episode(
    layout: KitchenLayout,
    container: str | None = None,
    *,
    seed: int = 0,
    cube_size: float = CUBE_SIZE,
    target: ContainerTarget | None = None,
    workcell: KitchenWorkcell | None = None,
) -> TaskResult:
    """One seeded episode of the container task in a fresh work cell around ``layout``.

    Parameters
    ----------
    layout : KitchenLayout
    container : str, optional
        Corpus id of the kitchen object to put the cube into; default the first
        placed object that truly affords ``drop_into``.
    seed : int, default 0
        Seeds where the cube is put down.
    cube_size : float, default CUBE_SIZE
    target : ContainerTarget, optional
        What the robot is told (e.g. from perception); default the container's
        ground truth. The result is judged against ``container`` either way.
    workcell : KitchenWorkcell, optional
        One to reuse (it is cleared); default a new one, closed afterwards.

    Raises
    ------
    ValueError
        If no container is given and no placed object affords ``drop_into``.
    """
    if container is None:
        containers = layout.with_affordance("drop_into")
        if not containers:
            raise ValueError("no object of the layout affords drop_into; name a container")
        container = containers[0].object_id
    own = workcell is None
    cell = KitchenWorkcell(layout) if own else workcell
    try:
        if not own:
            cell.clear()
        cube = place_cube(cell, np.random.default_rng(seed), size=cube_size)
        body = cell.body_of(container)
        return put_into(cell, cube, body if target is None else target, truth=body)
    finally:
        if own:
            cell.close()


def wait_for_rest(workcell, cube: Cube) -> int:
    """Step until the cube stays put for 0.5 s (at most 5 s); returns the steps taken."""
    for step in range(0, _MAX_WAIT_STEPS, _REST_WINDOW):
        if _still(workcell, cube):
            return step + _REST_WINDOW
    return _MAX_WAIT_STEPS


def _still(workcell, cube) -> bool:
    """Whether the cube stays within _REST_RADIUS of its mean over the next _REST_WINDOW steps."""
    seen = []
    for _ in range(0, _REST_WINDOW, _REST_SAMPLE):
        for _ in range(_REST_SAMPLE):
            p.stepSimulation(physicsClientId=workcell.client)
        seen.append(workcell.pose(cube.body)[0])
    seen = np.array(seen)
    return bool(np.linalg.norm(seen - seen.mean(axis=0), axis=1).max() < _REST_RADIUS)


def _cube_target(workcell, cube) -> Target:
    """What perception would see of the cube: its top face and corners, from the ground truth."""
    position, orientation = workcell.pose(cube.body)
    rotation = np.array(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)
    grid = np.linspace(-0.5, 0.5, 5) * cube.size
    top = np.array([(x, y, cube.size / 2) for x in grid for y in grid])
    points = np.concatenate([top, _corners(cube.size)]) @ rotation.T + position
    return Target(points, rotation[:, 0], TABLE_TOP_Z)


def _corners(size) -> np.ndarray:
    half = size / 2
    return np.array(
        [(x, y, z) for x in (-half, half) for y in (-half, half) for z in (-half, half)]
    )


def _cube_bottom(workcell, cube) -> float:
    """Height of the cube's lowest corner, metres (exact, unlike the padded AABB)."""
    position, orientation = workcell.pose(cube.body)
    rotation = np.array(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)
    return float((_corners(cube.size) @ rotation.T)[:, 2].min() + position[2])


def _body_under(workcell, xy) -> int | None:
    """The kitchen body whose footprint holds ``xy``, else the one nearest to it."""
    distances = {body: polygon_distance(xy, workcell.bounds(body)[0]) for body in workcell.kitchen}
    return min(distances, key=distances.get) if distances else None


# ------------------------------------------------------------------ stirring


@dataclass(frozen=True)
class StirResult:
    """The outcome of :func:`stir_in`.

    Attributes
    ----------
    success : bool
        Held, no collision, and the tool's tip was in the container (over its
        footprint, under its rim) at :data:`STIR_SUCCESS` of the stirring waypoints.
    grasped, collided : bool
        As in :class:`TaskResult`.
    reach : float
        Fraction of the stirring waypoints at which the tip was in the container.
    depth : float
        Largest depth of the tip under the rim, metres (negative: it stayed above).
    motion : MotionReport
    """

    success: bool
    grasped: bool
    collided: bool
    reach: float
    depth: float
    motion: MotionReport


#: Fraction of the stirring waypoints with the tool's tip in the container for success.
STIR_SUCCESS = 0.75
_STIR_GRASP = 0.12  # grasp this far along the tool from the end it is held by (fraction)
_STIR_DEPTH = 0.5  # the tip goes this fraction of the container's height under the rim ...
_STIR_MAX_DEPTH = 0.06  # ... at most this deep, metres
_STIR_RADIUS = 0.03  # m: radius of the stirring circle, at most ...
_STIR_ROOM = 0.25  # ... this fraction of the container's smaller width
_STIR_WAYPOINTS = 8  # around one circle
_STIR_SPEED = 0.15  # m/s


def stir_in(
    workcell: KitchenWorkcell,
    tool: int,
    container,
    *,
    truth: int | None = None,
    seen=None,
    obstacles=None,
) -> StirResult:
    """Pick up ``tool`` by its narrower end, hold it hanging down, and stir in ``container``.

    The tool (a kitchen body made ``movable`` in the work cell) is grasped from
    above near its narrower end (a handle, rather than a spoon's bowl); the
    hand then turns 90 degrees about the fingers' axis so that the tool hangs
    down, carries it over the container, lowers its tip under the rim and
    moves it once around a small circle.

    Parameters
    ----------
    workcell : KitchenWorkcell
    tool : int
        A movable kitchen body.
    container : int or ContainerTarget
        As in :func:`put_into`.
    truth : int, optional
        The body the tip is judged against; as in :func:`put_into`.
    seen : array_like, shape (n, 3), optional
        The tool's points as perception saw them, world frame: where it is
        grasped is planned from them. Default: its whole mesh (ground truth).
        Once held, the tool is followed by its body's pose, as a robot that
        knows what its hand holds would.
    obstacles : array_like, shape (m, 3), optional
        Seen points of everything else, world frame: the grasp moves along the
        tool, away from its narrower end if need be, until the hand clears them
        (:func:`~affordpcl.robot.actions.clear_grasp_position`).

    Returns
    -------
    StirResult
        The arm ends where the stirring ended, the tool still in the container:
        how it gets out (the forearm is low beside the container while the tool
        hangs) is left to the caller.
    """
    if isinstance(container, (int, np.integer)):
        truth = int(container) if truth is None else truth
        container = container_target(workcell, int(container))
    elif truth is None:
        truth = _body_under(workcell, container.centroid[:2])
    robot, watch = workcell.robot, (tool,)
    points = _mesh_points(workcell, tool) if seen is None else _seen_points(seen)
    target, pos = _tool_target(points)
    if obstacles is not None:
        pos = clear_grasp_position(target, pos, obstacles, min_height=robot.min_height)
    motion = pick(robot, target, pos, watch)
    grasped = robot.finger_distance() > _HELD / 2  # a handle can be thin
    reach, depth = 0.0, -np.inf
    if grasped and not motion.touched_forbidden:
        report, reach, depth = _stir(workcell, tool, container, truth, watch)
        motion = motion.merge(report)
    grasped = grasped and robot.finger_distance() > _HELD / 2
    collided = bool(motion.touched_forbidden)
    success = grasped and not collided and reach >= STIR_SUCCESS
    return StirResult(bool(success), bool(grasped), collided, float(reach), float(depth), motion)


def _stir(workcell, tool, container, truth, watch):
    """Lift the held tool, turn it down, carry it over the container, dip it in and circle."""
    robot = workcell.robot
    hand, level = robot.tool_pose()
    points = _mesh_points(workcell, tool)
    length = np.linalg.norm(points - hand, axis=1).max()  # how far it can hang below the hand
    carry_z = max(workcell.tallest(), container.top_z) + length + _CARRY_CLEARANCE
    hanging = _hanging(points, hand, level)
    dip = min(_STIR_DEPTH * container.extent[2], _STIR_MAX_DEPTH)
    radius = min(_STIR_RADIUS, _STIR_ROOM * container.extent[:2].min())
    above = np.array([*container.centroid[:2], carry_z])

    def joint_move(point, orientation):
        return lambda: robot.move_joints(robot.inverse_kinematics(point, orientation), watch=watch)

    # Up with the tool level, high enough for it to hang; turned there; over the container.
    report = MotionReport()
    for move in (
        joint_move((*hand[:2], carry_z), level),
        joint_move((*hand[:2], carry_z), hanging),
        joint_move(above, hanging),
    ):
        report = report.merge(move())
        if report.touched_forbidden:
            return report, 0.0, -np.inf
    hang = robot.tool_pose()[0][2] - _tip(workcell, tool)[2]  # measured, now that it hangs
    centre = np.array([*above[:2], container.top_z - dip + hang])
    report = report.merge(robot.move_line(centre, speed=_SPEED, orientation=hanging, watch=watch))
    footprint, _, high = workcell.bounds(truth) if truth is not None else (None, None, None)
    inside, depth = [], -np.inf
    for k in range(_STIR_WAYPOINTS + 1):
        if report.touched_forbidden:
            break
        angle = 2 * np.pi * k / _STIR_WAYPOINTS
        point = centre + radius * np.array([np.cos(angle), np.sin(angle), 0.0])
        report = report.merge(
            robot.move_line(point, speed=_STIR_SPEED, orientation=hanging, watch=watch)
        )
        tip = _tip(workcell, tool)
        if truth is not None:
            depth = max(depth, high[2] - tip[2])
            inside.append(inside_polygon(tip[:2], footprint) and tip[2] < high[2] - _UNDER_RIM)
    return report, (float(np.mean(inside)) if inside else 0.0), depth


def _mesh_points(workcell, body) -> np.ndarray:
    """A kitchen body's mesh vertices where it is now, world frame (its ground truth)."""
    placement = workcell.kitchen[body]
    position, orientation = workcell.pose(body)
    vertices = np.asarray(placement.mesh.vertices, dtype=np.float64)
    centred = vertices - (vertices.min(axis=0) + vertices.max(axis=0)) / 2
    rotation = np.array(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)
    return centred @ rotation.T + position


def _seen_points(seen) -> np.ndarray:
    points = np.asarray(seen, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3 or len(points) < 3:
        raise ValueError(f"seen must be an (n >= 3, 3) array of points, got shape {points.shape}")
    if not np.isfinite(points).all():
        raise ValueError("seen holds non-finite coordinates")
    return points


def _tool_target(points) -> tuple[Target, float]:
    """The tool seen as ``points`` (world frame), and where to grasp it: near its narrower end."""
    flat = points[:, :2] - points[:, :2].mean(axis=0)
    axis = np.linalg.eigh(np.cov(flat.T))[1][:, -1]
    target = Target(points, np.array([*axis, 0.0]), TABLE_TOP_Z)
    # grasp_point measures positions along the axis turned towards +x.
    axis = -axis if axis[0] < 0 or (abs(axis[0]) < 1e-9 and axis[1] < 0) else axis
    along, across = flat @ axis, flat @ np.array([-axis[1], axis[0]])
    span = along.max() - along.min()
    ends = [along < along.min() + 0.2 * span, along > along.max() - 0.2 * span]
    widths = [np.ptp(across[end]) for end in ends]
    return target, (_STIR_GRASP if widths[0] <= widths[1] else 1 - _STIR_GRASP)


def _hanging(points, hand, orientation) -> np.ndarray:
    """The hand turned 90 degrees about the fingers' axis, so that the held tool hangs down.

    ``points`` are the tool's, ``hand`` and ``orientation`` the grasp's pose.
    """
    rotation = np.array(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)
    fingers = rotation[:, 1]  # the hand's y axis: the fingers close along it
    away = points.mean(axis=0) - hand
    away -= fingers * (away @ fingers)
    # Turning by +90 degrees about the fingers' axis takes `away` to fingers x away.
    sign = -np.sign(np.cross(fingers, away)[2]) or 1.0
    turn = p.getQuaternionFromAxisAngle(fingers.tolist(), sign * np.pi / 2)
    return np.array(p.multiplyTransforms((0, 0, 0), turn, (0, 0, 0), orientation)[1])


def _tip(workcell, tool) -> np.ndarray:
    """The tool's lowest point now, world frame."""
    points = _mesh_points(workcell, tool)
    return points[np.argmin(points[:, 2])]
