"""Partial views of object meshes, as a Kinect would see them, and their descriptors.

Paper 1 (Fig. 2) makes training data from scanned meshes by rendering them
from virtual sensors spread over a sphere. Here:

* Viewpoints lie on the upper part of a sphere around the object's bounding
  box centre (objects stand on a table and a robot looks down at them), at
  elevations 15-70 degrees and 0.7-1.3 m away: a Kinect on a robot sees
  tabletop objects from 0.5-1.5 m, and closer views would inflate the point
  count and the detail far beyond what the robot gets. Directions follow a
  Fibonacci spiral over the band (even coverage for any count, like PCL's
  tessellated sphere) turned by a seeded random azimuth; distances are drawn
  per view. The mesh's +z is up; meshes are used in their own frame.
* ``mode="sphere"`` (training views): the mesh alone is rendered by the C++
  z-buffer with Kinect noise (the model of :mod:`affordpcl.sim.noise`, drawn
  by a counter-based generator in C++), and only its pixels are turned into
  points, in one call that releases the GIL (``_core.render_object_view``).
* ``mode="scene"`` (test views): the object stands on a table (a box), the
  whole frame is rendered with noise, the table is removed by RANSAC and the
  object found by Euclidean clustering (:func:`affordpcl.perception.segment_objects`),
  as on the robot; the cluster that best overlaps the object's ground-truth
  pixels is the view.

Clouds are in each view's optical frame (sensor at the origin), which is what
the descriptors expect for orienting normals. pybullet's TinyRenderer stays the
renderer of robot scenes; tests/test_views.py checks that both renderers agree.
"""

from __future__ import annotations

import numbers
import warnings
from dataclasses import asdict, dataclass

import numpy as np

from .. import _core, perception
from ..sim import noise as kinect
from ..sim import rasterizer
from ..sim.camera import KinectCamera
from .mesh import mesh_arrays
from .view_cache import ViewCache, content_key
from .view_set import ViewSet

__all__ = [
    "VIEW_CODE_VERSION",
    "SceneView",
    "ViewParams",
    "ViewSet",
    "corpus_views",
    "find_object",
    "object_views",
    "render_scene_view",
    "scene_views",
    "sphere_viewpoints",
    "view_poses",
]

#: Version of the view generation (viewpoints, rendering, noise, segmentation of
#: scene views). Descriptor caches record it with perception.DESCRIPTOR_VERSION:
#: bump it whenever a change alters the views made for the same parameters.
VIEW_CODE_VERSION = 1

_OBJECT_ID, _TABLE_ID = 1, 2
#: Thickness of the table box in scene views, in metres.
TABLE_THICKNESS = 0.03
#: Voxel grid of the scene pipeline in scene views, metres: planes and clusters
#: are found on 5 mm voxels (faster than full resolution, same clusters: docs/decisions.md,
#: "Scene views are segmented on 5 mm voxels") and mapped back to the full-resolution points.
SCENE_VOXEL_SIZE = 0.005


@dataclass(frozen=True)
class ViewParams:
    """How views of an object are made.

    Parameters
    ----------
    n_views : int, default 15
        Views per object (paper 1 tests on 10-20 views per object).
    elevation : (float, float), default (15, 70) degrees in radians
        Range of the camera's elevation above the horizontal plane through the
        object's centre, radians; must lie in (-pi/2, pi/2).
    distance : (float, float), default (0.7, 1.3)
        Range of the camera's distance to the object's centre, metres.
    noise : bool, default True
        Kinect depth noise (:mod:`affordpcl.sim.noise` defaults).
    width, height : int, default 640 and 480
        Image size, pixels (58 x 45 degree field of view at any size).
    descriptor : {"relations_convexity", "relations", "esf"}, default
        `perception.DEFAULT_DESCRIPTOR` ("relations_convexity")
        Paper 1's 144-D relation histogram (:func:`~affordpcl.perception.describe`),
        the same split by pair convexity (288-D) or PCL's 640-D ESF
        (:func:`~affordpcl.perception.esf_descriptor`); see
        :func:`~affordpcl.perception.describe_as`.
    min_points : int, default 50
        Views with fewer object points are skipped.
    table_size : (float, float), default (1.2, 0.8)
        Table top in scene views, metres (x, y), centred under the object.
    """

    n_views: int = 15
    elevation: tuple = (float(np.radians(15.0)), float(np.radians(70.0)))
    distance: tuple = (0.7, 1.3)
    noise: bool = True
    width: int = 640
    height: int = 480
    descriptor: str = perception.DEFAULT_DESCRIPTOR
    min_points: int = 50
    table_size: tuple = (1.2, 0.8)

    def __post_init__(self):
        _integer("n_views", self.n_views, 1, 100_000)
        _integer("width", self.width, 16, 8192)
        _integer("height", self.height, 16, 8192)
        _integer("min_points", self.min_points, 3, 10**7)
        low, high = _interval("elevation", self.elevation)
        if not -np.pi / 2 < low <= high < np.pi / 2:
            raise ValueError(
                f"elevation must satisfy -pi/2 < low <= high < pi/2 radians, got {self.elevation}"
            )
        low, high = _interval("distance", self.distance)
        if not 0.1 <= low <= high <= 20.0:
            raise ValueError(
                f"distance must satisfy 0.1 <= low <= high <= 20 m, got {self.distance}"
            )
        width, depth = _pair("table_size", self.table_size)
        if not (0 < width <= 20 and 0 < depth <= 20):
            raise ValueError(f"table_size must be two sizes in (0, 20] m, got {self.table_size}")
        if not isinstance(self.noise, bool):
            raise ValueError(f"noise must be True or False, got {self.noise!r}")
        if self.descriptor not in perception.DESCRIPTOR_KINDS:
            raise ValueError(
                f"descriptor must be one of {sorted(perception.DESCRIPTOR_KINDS)}, "
                f"got {self.descriptor!r}"
            )
        # Tuples, so that equal parameters hash and serialise alike.
        for name in ("elevation", "distance", "table_size"):
            object.__setattr__(self, name, tuple(float(v) for v in getattr(self, name)))

    @property
    def descriptor_size(self) -> int:
        """Length of one descriptor vector."""
        return perception.DESCRIPTOR_KINDS[self.descriptor]

    def camera(self) -> KinectCamera:
        """The simulated Kinect of these views."""
        return KinectCamera(width=self.width, height=self.height, noise=self.noise)

    def to_dict(self) -> dict:
        """JSON-ready parameters (cache keys, ViewSet metadata)."""
        return asdict(self)


def _integer(name, value, low, high):
    if (
        isinstance(value, bool)
        or not isinstance(value, numbers.Integral)
        or not low <= value <= high
    ):
        raise ValueError(f"{name} must be an integer in [{low}, {high}], got {value!r}")


def _pair(name, value):
    try:
        first, second = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be two numbers, got {value!r}") from None
    if not (np.isfinite(first) and np.isfinite(second)):
        raise ValueError(f"{name} must be two finite numbers, got {value!r}")
    return first, second


def _interval(name, value):
    low, high = _pair(name, value)
    if low > high:
        raise ValueError(f"{name} must be (low, high) with low <= high, got {value!r}")
    return low, high


def _seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    return int(seed)


def sphere_viewpoints(
    n, *, seed=0, elevation=ViewParams.elevation, distance=ViewParams.distance
) -> np.ndarray:
    """Camera positions on the upper band of a sphere around an object.

    Parameters
    ----------
    n : int
        Number of viewpoints.
    seed : int, default 0
        Seeds the azimuth of the spiral and the distances.
    elevation : (float, float), default (15, 70) degrees, in radians
        Elevation range above the horizontal plane.
    distance : (float, float), default (0.7, 1.3)
        Distance range, metres; each view draws its distance uniformly.

    Returns
    -------
    numpy.ndarray, shape (n, 3), float64
        Eye offsets from the object's centre, metres (z up). Directions are
        spread evenly (equal areas) over the band along a Fibonacci spiral.
    """
    params = ViewParams(n_views=n, elevation=elevation, distance=distance)
    rng = np.random.default_rng(_seed(seed))
    low, high = np.sin(params.elevation[0]), np.sin(params.elevation[1])
    heights = low + (high - low) * (np.arange(n) + 0.5) / n  # equal-area bands
    golden_angle = np.pi * (3.0 - np.sqrt(5.0))
    azimuths = rng.uniform(0, 2 * np.pi) + golden_angle * np.arange(n)
    radii = np.sqrt(1.0 - heights**2)
    directions = np.stack([radii * np.cos(azimuths), radii * np.sin(azimuths), heights], axis=1)
    return directions * rng.uniform(*params.distance, size=(n, 1))


def _mesh_arrays(mesh) -> tuple[np.ndarray, np.ndarray]:
    """Validated (vertices (V, 3) float64, faces (F, 3) int64) of a Mesh-like object in metres."""
    vertices, faces = mesh_arrays(mesh)
    extent = vertices.max(axis=0) - vertices.min(axis=0)
    if extent.max() > 5.0:
        raise ValueError(f"mesh extent {extent.max():.3g} is absurd for an object in metres")
    return vertices, faces


def _centre(vertices: np.ndarray) -> np.ndarray:
    return (vertices.max(axis=0) + vertices.min(axis=0)) / 2


def view_poses(mesh, *, params: ViewParams = ViewParams(), seed=0) -> list[np.ndarray]:
    """The camera poses of `object_views` and `scene_views`, in the mesh's frame.

    Returns
    -------
    list of numpy.ndarray, shape (4, 4)
        ``world_from_optical`` per view (world = the mesh's coordinates), each
        looking at the centre of the mesh's bounding box, z up.
    """
    vertices, _ = _mesh_arrays(mesh)
    target = _centre(vertices)
    eyes = target + sphere_viewpoints(
        params.n_views, seed=_seed(seed), elevation=params.elevation, distance=params.distance
    )
    return [KinectCamera.look_at(eye, target) for eye in eyes]


def _view_seeds(seed: int, n: int) -> np.ndarray:
    """Noise seed of each view, independent of the viewpoint draws."""
    return np.random.SeedSequence([seed, 0x5EED]).generate_state(n, dtype=np.uint64)


def _pinhole(params: ViewParams):
    """The core's camera: the intrinsics of the KinectCamera of these views."""
    return rasterizer._pinhole(params.camera())


def _noise(params: ViewParams):
    """The C++ noise parameters: sim.noise's defaults, or None without noise."""
    if not params.noise:
        return None
    noise = _core.KinectNoiseParams()
    noise.sigma_base, noise.sigma_quad, noise.z_ref = (
        kinect.SIGMA_BASE,
        kinect.SIGMA_QUAD,
        kinect.Z_REF,
    )
    noise.lateral_px = kinect.LATERAL_PX
    noise.min_depth, noise.max_depth = kinect.MIN_DEPTH, kinect.MAX_DEPTH
    return noise


def _optical(vertices: np.ndarray, faces: np.ndarray, pose: np.ndarray, mesh_id: int):
    """A mesh moved from the world into the camera's optical frame: p_o = R^T (p_w - t)."""
    optical = np.ascontiguousarray((vertices - pose[:3, 3]) @ pose[:3, :3], dtype=np.float32)
    return optical, faces, mesh_id


def object_views(mesh, *, params: ViewParams = ViewParams(), seed=0) -> list[np.ndarray]:
    """Noisy partial clouds of a mesh seen from `view_poses` (sphere mode, training views).

    Parameters
    ----------
    mesh : Mesh
        Vertices (V, 3) in metres, z up, and faces (F, 3).
    params : ViewParams
    seed : int, default 0
        Seeds the viewpoints and the noise: same seed, same clouds.

    Returns
    -------
    list of numpy.ndarray, shape (N_i, 3), float32
        One cloud per view, in that view's optical frame, metres; a view that
        sees nothing of the object gives an empty (0, 3) array.
    """
    vertices, faces = _mesh_arrays(mesh)
    seed = _seed(seed)
    pinhole, noise = _pinhole(params), _noise(params)
    views = []
    for pose, view_seed in zip(
        view_poses(mesh, params=params, seed=seed), _view_seeds(seed, params.n_views)
    ):
        points, _ = _core.render_object_view(
            pinhole,
            [_optical(vertices, faces, pose, _OBJECT_ID)],
            _OBJECT_ID,
            noise,
            int(view_seed),
        )
        views.append(points)
    return views


def _table(vertices: np.ndarray, size) -> tuple[np.ndarray, np.ndarray]:
    """A box whose top touches the lowest vertex of the mesh, centred under it."""
    (x, y, _), bottom = _centre(vertices), vertices[:, 2].min()
    half_x, half_y = size[0] / 2, size[1] / 2
    corners = np.array(
        [
            [x + sx * half_x, y + sy * half_y, bottom - dz]
            for dz in (0.0, TABLE_THICKNESS)
            for sx in (-1, 1)
            for sy in (-1, 1)
        ]
    )
    # Corner k = 4 * (bottom layer) + 2 * (x side) + (y side); two triangles per face.
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    faces = np.array(
        [tri for a, b, c, d in quads for tri in ((a, b, c), (a, c, d))], dtype=np.int64
    )
    # Wind every triangle counter-clockwise seen from outside: our z-buffer draws
    # both sides, but pybullet's TinyRenderer culls back faces, and the same
    # table must look the same to both renderers.
    a, b, c = (corners[faces[:, k]] for k in range(3))
    inward = np.einsum("ij,ij->i", np.cross(b - a, c - a), a + b + c - 3 * corners.mean(axis=0)) < 0
    faces[inward] = faces[inward][:, ::-1]
    return corners, faces


@dataclass(frozen=True)
class SceneView:
    """One test view through the scene pipeline.

    Attributes
    ----------
    points : numpy.ndarray, shape (N, 3), float32
        The chosen cluster, optical frame, metres (empty if no cluster overlaps the object).
    pixels : numpy.ndarray, shape (N,), int64
        Flat pixel index of each point.
    iou : float
        Intersection over union of the cluster's pixels with the object's
        ground-truth pixels (those whose noisy depth sample came from the object).
    """

    points: np.ndarray
    pixels: np.ndarray
    iou: float


def render_scene_view(mesh, pose, *, params: ViewParams = ViewParams(), seed=0) -> SceneView:
    """Render `mesh` standing on a table from `pose` and find it again by segmentation.

    Parameters
    ----------
    mesh : Mesh
        Metres, z up; the table top touches its lowest vertex.
    pose : numpy.ndarray, shape (4, 4)
        ``world_from_optical`` in the mesh's frame, e.g. from `view_poses`.
    params : ViewParams
    seed : int, default 0
        Noise and RANSAC seed.
    """
    vertices, faces = _mesh_arrays(mesh)
    pose = np.asarray(pose, dtype=np.float64)
    if pose.shape != (4, 4) or not np.isfinite(pose).all():
        raise ValueError("pose must be a finite 4 x 4 matrix")
    table_vertices, table_faces = _table(vertices, params.table_size)
    meshes = [
        _optical(vertices, faces, pose, _OBJECT_ID),
        _optical(table_vertices, table_faces, pose, _TABLE_ID),
    ]
    cloud, depth, ids = _core.render_sensor_frame(
        _pinhole(params), meshes, _noise(params), _seed(seed)
    )
    truth = np.flatnonzero((ids.reshape(-1) == _OBJECT_ID) & np.isfinite(depth.reshape(-1)))
    return find_object(cloud, truth, params=params, seed=seed)


def find_object(cloud, truth, *, params: ViewParams = ViewParams(), seed=0) -> SceneView:
    """The scene pipeline on a sensor frame: table removed, clusters, the one on the object.

    Parameters
    ----------
    cloud : numpy.ndarray, shape (H, W, 3), float32
        Organized cloud in the optical frame, NaN where there is no depth.
    truth : numpy.ndarray of int
        Ascending flat pixel indices of the object's ground-truth pixels.
    params : ViewParams
        ``min_points`` is the smallest cluster.
    seed : int, default 0
        RANSAC seed.
    """
    from ..evaluate.segmentation import match_objects  # lazily: evaluate imports corpus

    empty = SceneView(np.zeros((0, 3), np.float32), np.zeros(0, np.int64), 0.0)
    if not np.isfinite(cloud).any():
        return empty
    segmentation = perception.segment_objects(
        cloud,
        voxel_size=SCENE_VOXEL_SIZE,
        plane_method="ransac",
        max_planes=1,
        cluster_method="euclidean",
        min_cluster_size=params.min_points,
        # The scene views of the recorded evaluations: the one plane removed, every
        # cluster kept (matching picks the object's).
        supports_only=False,
        object_rule=None,
        describe=False,
        seed=_seed(seed) % 2**32,
    )
    # The one truth object (label 0) against the clusters (label k), over the pixels in either:
    # the IoUs do not depend on the rest.
    predicted = segmentation.labels(cloud.size // 3)
    labels = np.full(predicted.size, -1, np.int64)
    labels[truth] = 0
    used = (labels >= 0) | (predicted >= 0)
    match = next(iter(match_objects(labels[used], predicted[used])), None)
    if match is None or match.predicted_id < 0:
        return empty
    best = segmentation.objects[match.predicted_id]
    return SceneView(best.points, best.indices, match.iou)


def scene_views(mesh, *, params: ViewParams = ViewParams(), seed=0) -> list[np.ndarray]:
    """Test views through the whole scene pipeline, one per `view_poses` pose.

    See `render_scene_view`. Returns the chosen cluster of each view, (N_i, 3)
    float32 in its optical frame; (0, 3) when segmentation lost the object.
    """
    seed = _seed(seed)
    return [
        render_scene_view(mesh, pose, params=params, seed=int(view_seed)).points
        for pose, view_seed in zip(
            view_poses(mesh, params=params, seed=seed), _view_seeds(seed, params.n_views)
        )
    ]


def _descriptors(clouds, params: ViewParams, seed: int) -> tuple[np.ndarray, int]:
    """Descriptors (k, D) of the clouds that have enough points, and the number skipped."""
    rows = []
    for cloud, view_seed in zip(clouds, _view_seeds(seed, len(clouds))):
        if len(cloud) < params.min_points:
            continue
        try:
            rows.append(perception.describe_as(cloud, params.descriptor, seed=int(view_seed)))
        except ValueError:  # too few texlets / degenerate cloud: no descriptor
            continue
    X = np.asarray(rows, dtype=np.float32).reshape(len(rows), params.descriptor_size)
    return X, len(clouds) - len(rows)


def _object_seed(seed: int, object_id: str) -> int:
    """A seed from (seed, object id): independent of the order and number of jobs."""
    words = np.frombuffer(object_id.encode("utf-8"), dtype=np.uint8).astype(np.uint32)
    return int(np.random.SeedSequence([seed, *words.tolist()]).generate_state(1, np.uint64)[0])


def _object_descriptors(
    obj, params: ViewParams, mode: str, seed: int, cache: ViewCache | None, kitchen=None
):
    """(descriptors, skipped views, placed) of one corpus object, from the cache when valid;
    `placed` is False for a kitchen-mode object that no kitchen scene could hold. `kitchen`:
    (the corpus the kitchen scenes are drawn from, what identifies it in the cache key)."""
    if mode == "kitchen" and not obj.metric_scale:  # a miniature among real-size objects
        return np.zeros((0, params.descriptor_size), np.float32), params.n_views, False
    try:
        mesh = obj.load_mesh()
        vertices, faces = _mesh_arrays(mesh)
    except (OSError, TypeError, ValueError) as error:
        raise ValueError(f"{obj.id}: cannot make views: {error}") from error
    key = content_key(
        {
            "view_code": VIEW_CODE_VERSION,
            "descriptor_version": perception.DESCRIPTOR_VERSION,
            "params": params.to_dict(),
            "mode": mode,
            "seed": seed,
            "id": obj.id,
            "category": obj.category,
            "affordances": np.asarray(obj.affordances).tolist(),
            **({} if kitchen is None else {"kitchen": kitchen[1]}),
        },
        vertices,
        faces,
    )
    cached = None if cache is None else cache.load(key, params.descriptor_size)
    if cached is not None:
        return (*cached, True)
    object_seed = _object_seed(seed, obj.id)
    placed = True
    if mode == "kitchen":
        from ..evaluate.kitchen_views import kitchen_views

        clouds, _, n_placed = kitchen_views(
            kitchen[0], obj.id, _view_seeds(object_seed, params.n_views)
        )
        placed = n_placed > 0
    else:
        make = object_views if mode == "sphere" else scene_views
        clouds = make(mesh, params=params, seed=object_seed)
    X, skipped = _descriptors(clouds, params, object_seed)
    if len(X) == 0:
        return X, skipped, placed  # corpus_views decides: an error, or an unseen object
    if cache is not None:
        cache.store(key, X, skipped)
    return X, skipped, True


def corpus_views(
    corpus,
    *,
    params: ViewParams = ViewParams(),
    mode: str = "sphere",
    seed=0,
    n_jobs: int = 1,
    cache_dir=None,
    progress: bool = True,
    unseen: str = "raise",
) -> ViewSet:
    """Descriptors of views of every object of a corpus.

    Parameters
    ----------
    corpus : iterable of objects with ``id``, ``category``, ``affordances``
        (0/1 vector over the 11 affordances) and ``load_mesh()``, e.g. a `Corpus`.
    params : ViewParams
    mode : {"sphere", "scene", "kitchen"}, default "sphere"
        `object_views` (training), `scene_views` (test: the object alone on a table,
        through the scene views' segmentation) or kitchen scenes of several objects of the
        corpus through `segment_objects`' defaults, as `predict` sees them
        (`evaluate.kitchen_views`; cached under a key of the whole corpus's content).
    seed : int, default 0
        Each object's views are seeded from (seed, object id), so results do
        not depend on `n_jobs` or on the order of the corpus.
    n_jobs : int, default 1
        Worker processes (joblib; -1: all cores).
    cache_dir : path, None or False, default None
        Descriptor cache; None: ``$AFFORDPCL_CACHE`` or ``~/.cache/affordpcl``;
        False: no cache. One file per object, keyed by its content (id, labels,
        mesh vertices and faces), the parameters, mode, seed and code versions.
    progress : bool, default True
        tqdm progress bar over objects.
    unseen : {"raise", "skip"}, default "raise"
        What to do with an object none of whose views has enough points for a
        descriptor (in scene mode: a thin object lying flat inside the table's
        plane band, which a robot's pipeline would not find either): raise, or
        leave it out, warn, and record it in ``meta["unseen"]`` ({id:
        {"category", "labels"}}; an evaluation counts it as an object nothing
        was predicted for).

    Returns
    -------
    ViewSet
        Views with too few points for a descriptor are skipped (a warning gives
        how many).

    Raises
    ------
    ValueError
        For bad arguments, or (unseen="raise") naming the object that yields no view at all.
    """
    _check_view_arguments(params, mode, unseen, n_jobs)
    seed = _seed(seed)
    objects = list(corpus)
    if not objects:
        raise ValueError("the corpus has no objects")
    ids = [obj.id for obj in objects]
    if len(set(ids)) != len(ids):
        raise ValueError("object ids must be unique")
    cache = None if cache_dir is False else ViewCache(cache_dir)
    X, counts, skipped_per_object, placed = _render_objects(
        objects, params, mode, seed, cache, n_jobs, progress
    )
    left_out = [obj.id for obj, held in zip(objects, placed) if not held]
    if left_out:
        warnings.warn(
            f"{len(left_out)} objects fit no kitchen scene (too large for the table region, "
            f"no stable pose, or not at metric scale), left out: {', '.join(left_out)}",
            RuntimeWarning,
            stacklevel=2,
        )
    unseen_objects = {
        obj.id: {
            "category": obj.category,
            "labels": np.asarray(obj.affordances, dtype=int).tolist(),
        }
        for obj, count, held in zip(objects, counts, placed)
        if count == 0 and held
    }
    if unseen_objects and unseen == "raise":
        raise ValueError(
            f"{next(iter(unseen_objects))}: none of its {params.n_views} {mode} "
            "views has enough points for a descriptor"
        )
    if unseen_objects:
        warnings.warn(
            f"{len(unseen_objects)} objects have no {mode} view with enough points for "
            f"a descriptor, left out: {', '.join(unseen_objects)}",
            RuntimeWarning,
            stacklevel=2,
        )
    skipped = sum(n for n, count in zip(skipped_per_object, counts) if count)
    total = sum(n + count for n, count in zip(skipped_per_object, counts) if count)
    if skipped:
        warnings.warn(
            f"{skipped} of {total} views skipped: too few points for a descriptor",
            RuntimeWarning,
            stacklevel=2,
        )
    return ViewSet(
        X=X,
        Y=np.repeat(np.array([obj.affordances for obj in objects], dtype=np.uint8), counts, axis=0),
        groups=np.repeat(np.array(ids, dtype=str), counts),
        categories=np.repeat(np.array([obj.category for obj in objects], dtype=str), counts),
        meta={
            "descriptor": params.descriptor,
            "params": params.to_dict(),
            "mode": mode,
            "seed": seed,
            "view_code": VIEW_CODE_VERSION,
            "descriptor_version": perception.DESCRIPTOR_VERSION,
            "skipped_views": skipped,
            "unseen": unseen_objects,
            "left_out": left_out,
        },
    )


def _check_view_arguments(params, mode: str, unseen: str, n_jobs) -> None:
    """TypeError / ValueError for `corpus_views` arguments it cannot work with."""
    if not isinstance(params, ViewParams):
        raise TypeError(f"params must be a ViewParams, got {type(params).__name__}")
    if mode not in ("sphere", "scene", "kitchen"):
        raise ValueError(f"mode must be 'sphere', 'scene' or 'kitchen', got {mode!r}")
    if unseen not in ("raise", "skip"):
        raise ValueError(f"unseen must be 'raise' or 'skip', got {unseen!r}")
    if isinstance(n_jobs, bool) or not isinstance(n_jobs, numbers.Integral) or n_jobs == 0:
        raise ValueError(f"n_jobs must be a non-zero integer, got {n_jobs!r}")


def _render_objects(objects, params, mode, seed, cache, n_jobs, progress) -> tuple:
    """(descriptors of every object's views in one array, views per object, skipped views per
    object, whether each could be placed), rendered in parallel. Each object's block is
    copied into the array as it arrives, the array allocated once for every view the objects
    can have: no view is held twice."""
    from joblib import delayed

    from ..parallel import iter_tasks

    kitchen = _kitchen_context(objects) if mode == "kitchen" else None
    jobs = (
        delayed(_object_descriptors)(obj, params, mode, seed, cache, kitchen) for obj in objects
    )
    stack = _Stack(len(objects) * params.n_views, params.descriptor_size)
    counts, skipped, placed = [], [], []
    for X, n, held in iter_tasks(
        jobs,
        total=len(objects),
        n_jobs=n_jobs,
        description=f"{mode} views",
        unit="object",
        progress=progress,
    ):
        stack.append(X)
        counts.append(len(X))
        skipped.append(n)
        placed.append(held)
    return stack.array(), counts, skipped, placed


def _kitchen_context(objects) -> tuple:
    """(the objects, what identifies their kitchen scenes in a cache key): a kitchen view
    depends on every object of the corpus (the others in its scene) and on the scene code."""
    from ..affordance_model import corpus_fingerprint
    from ..evaluate.kitchen_views import KITCHEN_OBJECTS, KITCHEN_VIEW_VERSION

    return objects, {
        "corpus": corpus_fingerprint(objects),
        "objects": KITCHEN_OBJECTS,
        "version": KITCHEN_VIEW_VERSION,
    }


class _Stack:
    """Rows appended into one preallocated array (grown only if more rows come than said)."""

    def __init__(self, capacity: int, width: int):
        self._capacity, self._width = capacity, width
        self._rows, self._n = None, 0

    def append(self, block: np.ndarray) -> None:
        if len(block) == 0:
            return
        if self._rows is None:
            self._rows = np.empty((max(self._capacity, len(block)), self._width), block.dtype)
        elif self._n + len(block) > len(self._rows):
            self._rows = np.concatenate([self._rows[: self._n], block])
            self._n = len(self._rows)
            return
        self._rows[self._n : self._n + len(block)] = block
        self._n += len(block)

    def array(self) -> np.ndarray:
        if self._rows is None:
            return np.zeros((0, self._width), dtype=np.float32)  # as _descriptors makes them
        self._rows.resize((self._n, self._width), refcheck=False)  # in place: no copy
        return self._rows
