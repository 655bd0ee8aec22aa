"""The perception core: planes, object clusters, texlets, descriptors, properties.

Thin, validated Python face of `affordpcl._core` (C++ on PCL). Every function
takes numpy arrays: points (N, 3) or organized (H, W, 3), float32 preferred
(other real dtypes are converted once), NaN for missing points; colours uint8
of the same shape. Indices are always into the flattened input (row-major for
organized clouds). Lengths are metres, angles radians. Long calls release the GIL.

Choices the papers leave open (docs/algorithms.md section 1.2, "Where the papers
leave gaps") are documented in the C++ headers under cpp/include/affordpcl/.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from . import _core
from ._validation import (
    as_colors,
    as_indices,
    as_points,
    check_grid,
    choice,
    count,
    flag,
    fraction,
    positive,
    require_finite_points,
    vector3,
)
from .choices import DEFAULT_DESCRIPTOR, DESCRIPTOR_KINDS  # light: the CLI offers them
from .plausibility import SEGMENTATION_RULE, ObjectRule

__all__ = [
    "DEFAULT_DESCRIPTOR",
    "DESCRIPTOR_KINDS",
    "DESCRIPTOR_VERSION",
    "ObjectProperties",
    "Plane",
    "PlaneRemoval",
    "Segmentation",
    "SegmentedObject",
    "Texlets",
    "describe",
    "describe_as",
    "esf_descriptor",
    "euclidean_clusters",
    "object_properties",
    "relation_histogram",
    "remove_planes",
    "segment_objects",
    "supervoxel_clusters",
    "texlets",
]

_NO_LIMIT = 2**31 - 1

#: Version of the descriptor's definition (texlets and relation histogram).
#: Trained models and descriptor caches record it and refuse another: bump it
#: whenever a change alters the descriptor computed for the same points.
DESCRIPTOR_VERSION = 1


@dataclass(frozen=True)
class Plane:
    """A plane n.p + d = 0 with unit normal facing the sensor at the origin (d >= 0)."""

    coefficients: np.ndarray  # (4,) float32
    inliers: np.ndarray  # int64 indices into the input cloud

    @property
    def normal(self) -> np.ndarray:
        return self.coefficients[:3]


@dataclass(frozen=True)
class PlaneRemoval:
    planes: list[Plane]  # largest first
    remaining: np.ndarray  # finite points in no plane, ascending int64


def _planes(raw) -> list[Plane]:
    return [Plane(p["coefficients"], p["inliers"]) for p in raw]


def remove_planes(
    points,
    *,
    method: str = "ransac",
    max_planes: int = 2,
    distance_threshold: float = 0.006,
    threshold_range: float = 1.0,
    min_inliers: int = 5000,
    max_iterations: int = 200,
    sample_size: int = 4000,
    seed: int = 0,
    angular_threshold: float = np.deg2rad(3.0),
    indices=None,
) -> PlaneRemoval:
    """Remove up to `max_planes` big planes (table, wall, floor).

    Parameters
    ----------
    points : (N, 3) or (H, W, 3) array
    method : "ransac" (any cloud; iterative RANSAC) or "organized" (organized
        clouds; PCL's organized multi-plane segmentation on integral-image normals).
    max_planes : int, default 2
    distance_threshold : float, default 0.006 m (organized: PCL's region distance threshold)
    threshold_range : float, default 1.0 m; depth noise grows with the
        square of the range, so beyond this range from the sensor the inlier
        threshold grows as distance_threshold * (range / threshold_range)**2;
        0 keeps it constant
    min_inliers : int, default 5000 points; a smaller plane is not removed and stops the search
    max_iterations : int, default 200 RANSAC hypotheses per plane
    sample_size : int, default 4000; RANSAC scores hypotheses on a random subset
        of this many points, then selects and refits inliers over all points
    seed : int, default 0; the subset is drawn from it (same seed, same planes)
    angular_threshold : float, default 3 degrees (organized only)
    indices : optional candidate indices (ransac only); default all finite points
    """
    points = as_points(points)
    require_finite_points(points)
    choice("method", method, {"ransac", "organized"})
    if method == "organized":
        if points.ndim != 3:
            raise ValueError("method='organized' needs an organized (H, W, 3) cloud")
        if indices is not None:
            raise ValueError("indices are not supported with method='organized'")
        params = _core.OrganizedPlaneParams()
        params.angular_threshold = positive("angular_threshold", angular_threshold)
        raw_fn = lambda: _core.remove_planes_organized(points, params)  # noqa: E731
    else:
        params = _core.RansacPlaneParams()
        params.max_iterations = count("max_iterations", max_iterations)
        params.sample_size = count("sample_size", sample_size, minimum=3)
        params.seed = count("seed", seed, minimum=0, maximum=2**32 - 1)
        subset = None if indices is None else _candidates(points, indices)
        if subset is not None and subset.size == 0:
            return PlaneRemoval([], subset)
        raw_fn = lambda: _core.remove_planes_ransac(points, subset, params)  # noqa: E731
    _set_plane_limits(params, max_planes, distance_threshold, threshold_range, min_inliers)
    raw = raw_fn()
    return PlaneRemoval(_planes(raw["planes"]), raw["remaining"])


def _set_plane_limits(
    params,
    max_planes,
    distance_threshold,
    threshold_range,
    min_inliers,
    names=("max_planes", "distance_threshold", "threshold_range", "min_inliers"),
):
    """Set the limits every plane method shares on `params` (RANSAC or organized);
    `names` are the caller's argument names, for errors."""
    params.max_planes = count(names[0], max_planes, minimum=0)
    params.distance_threshold = positive(names[1], distance_threshold)
    params.threshold_range = positive(names[2], threshold_range, allow_zero=True)
    params.min_inliers = count(names[3], min_inliers, minimum=3)


def _cluster_params(tolerance, min_size, max_size, names=("tolerance", "min_size", "max_size")):
    """Euclidean clustering parameters; `names` are the caller's argument names, for errors."""
    params = _core.EuclideanClusterParams()
    params.tolerance = positive(names[0], tolerance)
    params.min_size = count(names[1], min_size)
    params.max_size = count(
        names[2], _NO_LIMIT if max_size is None else max_size, minimum=params.min_size
    )
    return params


def _candidates(points: np.ndarray, indices) -> np.ndarray:
    flat = points.reshape(-1, 3)
    if indices is None:
        return np.flatnonzero(np.isfinite(flat).all(axis=1)).astype(np.int64)
    subset = as_indices(indices, len(flat))
    if not np.isfinite(flat[subset]).all():
        raise ValueError("indices select non-finite points")
    return subset


def euclidean_clusters(
    points,
    indices=None,
    *,
    tolerance: float = 0.02,
    min_size: int = 100,
    max_size: int | None = None,
    method: str = "kdtree",
) -> list[np.ndarray]:
    """Euclidean cluster extraction; each cluster an ascending int64 index array, largest first.

    Parameters
    ----------
    indices : points that may form clusters (default: all finite points)
    tolerance : float, default 0.02 m; neighbours closer than this join a cluster
    min_size, max_size : cluster size bounds in points (default 100, unbounded)
    method : "kdtree" (PCL EuclideanClusterExtraction, any cloud) or "organized"
        (PCL's organized connected components over the pixel grid; organized clouds)
    """
    points = as_points(points)
    require_finite_points(points)
    choice("method", method, {"kdtree", "organized"})
    params = _cluster_params(tolerance, min_size, max_size)
    subset = _candidates(points, indices)
    if method == "organized":
        if points.ndim != 3:
            raise ValueError("method='organized' needs an organized (H, W, 3) cloud")
        return list(_core.organized_clusters(points, subset, params))
    return list(_core.euclidean_clusters(points, subset, params))


_SUPERVOXEL_DEFAULTS = _core.SupervoxelParams()


def _supervoxel_params(**overrides):
    params = _core.SupervoxelParams()
    for name, value in overrides.items():
        if value is None:
            continue
        if name in ("sanity_check", "extended_convexity"):
            setattr(params, name, bool(value))
        elif name in ("min_segment_size", "min_size", "max_size"):
            setattr(
                params, name, count(name, value, minimum=0 if name == "min_segment_size" else 1)
            )
        else:
            setattr(
                params,
                name,
                positive(
                    name,
                    value,
                    allow_zero=name.endswith("importance")
                    or name in ("concavity_tolerance", "color_merge_distance"),
                ),
            )
    if params.seed_resolution <= params.voxel_resolution:
        raise ValueError("seed_resolution must be larger than voxel_resolution")
    if params.max_size < params.min_size:
        raise ValueError("max_size must be >= min_size")
    return params


def supervoxel_clusters(
    points,
    colors=None,
    indices=None,
    *,
    voxel_resolution: float = _SUPERVOXEL_DEFAULTS.voxel_resolution,
    seed_resolution: float = _SUPERVOXEL_DEFAULTS.seed_resolution,
    color_importance: float = _SUPERVOXEL_DEFAULTS.color_importance,
    spatial_importance: float = _SUPERVOXEL_DEFAULTS.spatial_importance,
    normal_importance: float = _SUPERVOXEL_DEFAULTS.normal_importance,
    concavity_tolerance: float = _SUPERVOXEL_DEFAULTS.concavity_tolerance,
    smoothness_threshold: float = _SUPERVOXEL_DEFAULTS.smoothness_threshold,
    color_merge_distance: float = _SUPERVOXEL_DEFAULTS.color_merge_distance,
    min_size: int = _SUPERVOXEL_DEFAULTS.min_size,
    max_size: int | None = None,
) -> list[np.ndarray]:
    """VCCS supervoxels (PCL SupervoxelClustering) merged by convexity (PCL LCCPSegmentation).

    As in paper 2 section 3.1. Objects that touch are separated where their
    surfaces meet at a concave edge, which distance-based clustering cannot do.

    Parameters
    ----------
    voxel_resolution : float, default 0.008 m (VCCS voxel size)
    seed_resolution : float, default 0.03 m (spacing of supervoxel seeds)
    color_importance, spatial_importance, normal_importance : VCCS weights
        (defaults 1.0, 0.4, 1.0; a high colour weight keeps supervoxels from
        straddling two touching objects of different colour)
    concavity_tolerance : float, default 0.35 rad (20 degrees); concave joints
        flatter than this still merge, so curved objects (bowls) stay whole
    smoothness_threshold : float, default 0.1 (LCCP smoothness check)
    color_merge_distance : float, default 20 (CIELAB units); LCCP also cuts single
        objects at concave joints (a duck's neck, a mug's handle), so adjacent
        segments whose mean colours are closer than this are joined again;
        0 disables the merge; without colours there is none
    min_size, max_size : output cluster size bounds in points
    """
    points = as_points(points)
    require_finite_points(points)
    colors = as_colors(colors, points)
    params = _supervoxel_params(
        voxel_resolution=voxel_resolution,
        seed_resolution=seed_resolution,
        color_importance=color_importance,
        spatial_importance=spatial_importance,
        normal_importance=normal_importance,
        concavity_tolerance=concavity_tolerance,
        smoothness_threshold=smoothness_threshold,
        color_merge_distance=color_merge_distance,
        min_size=min_size,
        max_size=_NO_LIMIT if max_size is None else max_size,
    )
    return list(_core.supervoxel_clusters(points, colors, _candidates(points, indices), params))


@dataclass(frozen=True)
class Texlets:
    """Planar surface patches of one object (see `texlets`)."""

    positions: np.ndarray  # (K, 3) float32 centroid of each patch
    normals: np.ndarray  # (K, 3) float32 unit normal facing the viewpoint
    colors: np.ndarray | None  # (K, 3) float32 mean colour in [0, 255]
    planarity: np.ndarray  # (K,) float32 in [0, 1]
    counts: np.ndarray  # (K,) points per patch
    cell_size: float = 0.01  # m, the cell edge used (grown on sparse clouds)

    def __len__(self) -> int:
        return len(self.planarity)


def _texlet_params(cell_size, min_points, min_planarity, viewpoint, adapt, prefix=""):
    """Texlet parameters; `prefix` turns names into the caller's argument names, for errors."""
    params = _core.TexletParams()
    params.cell_size = positive(prefix + "cell_size", cell_size)
    params.adapt_to_spacing = flag(prefix + "adapt_to_spacing", adapt)
    params.min_points = count(prefix + "min_points", min_points, minimum=3)
    params.min_planarity = fraction(prefix + "min_planarity", min_planarity)
    params.viewpoint = [float(v) for v in vector3("viewpoint", viewpoint)]
    return params


def _object_subset(points: np.ndarray, indices):
    """Indices of the finite points of an object (None = all points, when all are finite)."""
    flat = points.reshape(-1, 3)
    finite = np.isfinite(flat).all(axis=1)
    if indices is None:
        return None if finite.all() else np.flatnonzero(finite).astype(np.int64)
    subset = as_indices(indices, len(flat))
    return subset[finite[subset]]


def texlets(
    points,
    colors=None,
    indices=None,
    *,
    cell_size: float = 0.01,
    min_points: int = 5,
    min_planarity: float = 0.2,
    viewpoint=(0.0, 0.0, 0.0),
    adapt_to_spacing: bool = True,
) -> Texlets:
    """Texlets of one object: planar patches from cubic cells of side `cell_size`.

    Parameters
    ----------
    points : the object's points (or a scene's, with `indices` selecting the object);
        non-finite points are ignored
    cell_size : float, default 0.01 m
    min_points : int, default 5 points per cell
    min_planarity : float, default 0.2; planarity (l1 - l0) / l1 of the sorted PCA
        eigenvalues l0 <= l1 <= l2 (cells whose points lie along a line or a thin sliver
        are dropped too)
    viewpoint : sensor position in the cloud's frame, default the origin; normals face it
    adapt_to_spacing : bool, default True; on a sparse cloud (the occupied cells
        hold fewer than `min_points / 2` points on average, e.g. a cloud downsampled to
        1 cm) the cell grows by sqrt(min_points / mean) so that a mean cell would hold
        `min_points`; denser clouds keep `cell_size`. The cell used is
        `Texlets.cell_size`. False always uses `cell_size`.
    """
    points = as_points(points)
    colors = as_colors(colors, points)
    subset = _object_subset(points, indices)
    if subset is not None and subset.size == 0:
        raise ValueError("the object has no finite points")
    params = _texlet_params(cell_size, min_points, min_planarity, viewpoint, adapt_to_spacing)
    check_grid(points if subset is None else points.reshape(-1, 3)[subset], cell_size, "cell_size")
    raw = _core.texlets(points, colors, subset, params)
    return Texlets(
        raw["positions"],
        raw["normals"],
        raw["colors"],
        raw["planarity"],
        raw["counts"],
        float(raw["cell_size"]),
    )


def relation_histogram(
    texlets_or_positions, normals=None, *, bins: int = 12, convexity: bool = False
) -> np.ndarray:
    """Paper 1's relation histogram, flattened to bins * bins values summing to 1.

    Rows are bins of the angle between texlet normals over [0, pi], columns bins
    of the centre distance divided by the object's largest texlet distance over
    [0, 1], over all unordered texlet pairs. Accepts a `Texlets` or (K, 3)
    positions with (K, 3) unit normals; needs K >= 2.

    convexity : bool, default False. Angles and distances are the same for a
        ball seen from outside and a bowl seen from inside; with True each pair
        also goes by the sign of (n_i - n_j) . (p_i - p_j) (normals facing the
        sensor: > 0 where the surface bulges towards it), giving 2 * bins * bins
        values: the concave-or-flat block, then the convex one. The two blocks
        add up to the plain histogram.
    """
    if isinstance(texlets_or_positions, Texlets):
        if normals is not None:
            raise ValueError("pass either a Texlets or positions and normals, not both")
        positions, normals = texlets_or_positions.positions, texlets_or_positions.normals
    else:
        positions = texlets_or_positions
        if normals is None:
            raise ValueError("normals are required with positions")
    positions = _texlet_array(positions, "positions")
    normals = _texlet_array(normals, "normals")
    if normals.shape != positions.shape:
        raise ValueError(f"normals must have the shape of positions {positions.shape}")
    if len(positions) < 2:
        raise ValueError(f"a relation histogram needs at least 2 texlets, got {len(positions)}")
    if not np.isfinite(positions).all() or not np.isfinite(normals).all():
        raise ValueError("positions and normals must be finite")
    bins = count("bins", bins, maximum=1024)
    return _core.relation_histogram(
        positions, normals, bins, bins, flag("convexity", convexity)
    ).reshape(-1)


def _texlet_array(array, name: str) -> np.ndarray:
    array = np.asarray(array)
    if not (np.issubdtype(array.dtype, np.floating) or np.issubdtype(array.dtype, np.integer)):
        raise TypeError(f"{name} must be a real numeric array, got dtype {array.dtype}")
    if array.ndim != 2 or array.shape[1] != 3:
        raise ValueError(f"{name} must have shape (K, 3), got {array.shape}")
    return np.ascontiguousarray(array, dtype=np.float32)


def describe(
    points,
    colors=None,
    *,
    cell_size: float = 0.01,
    min_points: int = 5,
    min_planarity: float = 0.2,
    viewpoint=(0.0, 0.0, 0.0),
    bins: int = 12,
    convexity: bool = False,
    adapt_to_spacing: bool = True,
) -> np.ndarray:
    """An object's points -> its (bins * bins,) relation-histogram descriptor (144-D by default;
    twice that with `convexity`, see `relation_histogram`).

    Texlet parameters as in `texlets`. Raises ValueError when the object yields
    fewer than 2 texlets (too few points or too small for `cell_size`).
    """
    patches = texlets(
        points,
        colors,
        cell_size=cell_size,
        min_points=min_points,
        min_planarity=min_planarity,
        viewpoint=viewpoint,
        adapt_to_spacing=adapt_to_spacing,
    )
    if len(patches) < 2:
        raise ValueError(
            f"the object yields {len(patches)} texlet(s) at cell_size={patches.cell_size:.3g} m;"
            " a descriptor needs at least 2"
        )
    return relation_histogram(patches, bins=bins, convexity=convexity)


#: Fewest finite points `esf_descriptor` accepts: PCL samples point triplets
#: and would spin forever on a handful of points.
ESF_MIN_POINTS = 16


def esf_descriptor(points, indices=None, *, seed: int = 0) -> np.ndarray:
    """PCL's Ensemble of Shape Functions (`pcl::ESFEstimation`): a (640,) global shape descriptor.

    The baseline against our relation histogram (paper 1 compares with global
    descriptors). PCL draws its 20,000 point triplets from a time-seeded rand();
    ours are drawn from `seed` (cpp/src/features.cpp), so the same points and
    seed give the same 640 values. The vector sums to 1. Scale is normalised.

    Parameters
    ----------
    points : (N, 3) or (H, W, 3) array in metres; non-finite points are ignored
    indices : optional indices selecting the object from a scene cloud
    seed : int, default 0; seed of the triplet sampling (0 <= seed < 2**64)

    Raises ValueError with fewer than 16 finite points or when they lie on a line.
    """
    points = as_points(points)
    subset = _object_subset(points, indices)
    n = len(points.reshape(-1, 3)) if subset is None else subset.size
    if n < ESF_MIN_POINTS:
        raise ValueError(f"ESF needs at least {ESF_MIN_POINTS} finite points, got {n}")
    seed = count("seed", seed, minimum=0, maximum=2**64 - 1)
    return _core.esf_descriptor(points, subset, seed)


def describe_as(points, kind: str, *, seed: int = 0) -> np.ndarray:
    """One object's descriptor of the named kind (`DESCRIPTOR_KINDS`), default parameters.

    "relations" is paper 1's 144-D relation histogram (`describe`),
    "relations_convexity" the same split by pair convexity (288-D), "esf" PCL's
    ESF (`esf_descriptor`, its triplets drawn from `seed`). The points are the
    object's, in the sensor's frame (normals face the origin). Raises ValueError
    when the object is too small or degenerate for the descriptor.
    """
    choice("descriptor", kind, set(DESCRIPTOR_KINDS))
    if kind == "esf":
        return esf_descriptor(points, seed=seed)
    return describe(points, convexity=kind == "relations_convexity")


#: Upper hue limits (degrees) of the colour names `ObjectProperties.colour_name` gives.
_HUE_NAMES = (
    (15, "red"),
    (45, "orange"),
    (70, "yellow"),
    (160, "green"),
    (200, "cyan"),
    (260, "blue"),
    (320, "purple"),
    (360, "red"),
)


@dataclass(frozen=True)
class ObjectProperties:
    """Paper 2's innate object features (see `object_properties`)."""

    n_points: int
    centroid: np.ndarray  # (3,) m
    extent: np.ndarray  # (3,) m along the principal axes, descending
    axes: np.ndarray  # (3, 3) principal axes as rows, major first
    area: float  # m^2 of visible surface
    eccentricity: float  # sqrt(1 - (b/a)^2) of the two largest principal std devs
    hue: float  # degrees of the dominant colour, NaN when achromatic
    saturation: float
    value: float
    dominant_rgb: np.ndarray  # (3,) mean RGB of the dominant colour, [0, 255]
    achromatic: bool

    @property
    def colour_name(self) -> str:
        """The dominant colour as a word (paper 2's "colour" feature): white, grey or black when
        achromatic, else the hue's name."""
        if self.achromatic:
            grey = float(np.mean(self.dominant_rgb)) / 255.0
            return "white" if grey > 0.8 else "black" if grey < 0.2 else "grey"
        return next(name for limit, name in _HUE_NAMES if self.hue < limit)

    def to_dict(self) -> dict:
        """JSON-ready dictionary (NaN becomes None)."""
        out = {}
        for name, value in self.__dict__.items():
            if isinstance(value, np.ndarray):
                value = value.tolist()
            elif isinstance(value, float) and not np.isfinite(value):
                value = None
            out[name] = value
        return out


def _properties(raw: dict) -> ObjectProperties:
    return ObjectProperties(
        **{k: (float(v) if isinstance(v, float) else v) for k, v in raw.items()}
    )


def object_properties(
    points, colors=None, indices=None, *, area_cell_size: float = 0.015
) -> ObjectProperties:
    """Dominant colour (hue), size (visible area, principal extents) and shape (eccentricity).

    Parameters
    ----------
    points, colors, indices : the object (indices select it from a scene cloud)
    area_cell_size : float, default 0.015 m; grid of the visible-area estimate
    """
    points = as_points(points)
    colors = as_colors(colors, points)
    subset = _object_subset(points, indices)
    n = len(points.reshape(-1, 3)) if subset is None else subset.size
    if n < 3:
        raise ValueError(f"object properties need at least 3 finite points, got {n}")
    params = _core.PropertyParams()
    params.area_cell_size = positive("area_cell_size", area_cell_size)
    check_grid(
        points if subset is None else points.reshape(-1, 3)[subset],
        area_cell_size,
        "area_cell_size",
    )
    return _properties(_core.object_properties(points, colors, subset, params))


@dataclass(frozen=True)
class SegmentedObject:
    """One object hypothesis of a scene."""

    indices: np.ndarray  # int64 into the flattened input cloud, ascending
    points: np.ndarray  # (n, 3) float32
    colors: np.ndarray | None  # (n, 3) uint8
    properties: ObjectProperties
    descriptor: np.ndarray | None  # (2 * bins * bins,) float32 (bins * bins without convexity);
    # NaN when < 2 texlets; None if not described
    n_texlets: int
    texlet_cell_size: float | None = None  # m, the texlet cell used; None if not described

    @property
    def centroid(self) -> np.ndarray:
        return self.properties.centroid

    @property
    def extent(self) -> np.ndarray:
        return self.properties.extent


@dataclass(frozen=True)
class Segmentation:
    objects: list[SegmentedObject]  # largest first
    planes: list[Plane]  # the support planes removed, largest first
    timings_ms: dict[str, float] = field(default_factory=dict)
    # Clusters the object rule refused, with its reason (`plausibility.ObjectRule`)
    rejected: list[tuple[SegmentedObject, str]] = field(default_factory=list)

    def labels(self, n_points: int) -> np.ndarray:
        """Per-point labels of the flattened input: object k -> k, plane -> -2, other -> -1."""
        out = np.full(n_points, -1, dtype=np.int64)
        for plane in self.planes:
            out[plane.inliers] = -2
        for k, obj in enumerate(self.objects):
            out[obj.indices] = k
        return out


def segment_objects(
    points,
    colors=None,
    *,
    voxel_size: float = 0.0,
    plane_method: str = "ransac",
    max_planes: int = 2,
    plane_distance: float = 0.006,
    plane_threshold_range: float = 1.0,
    min_plane_inliers: int = 5000,
    supports_only: bool = True,
    cluster_method: str = "supervoxel",
    cluster_tolerance: float = 0.02,
    min_cluster_size: int = 100,
    max_cluster_size: int | None = None,
    supervoxel: dict | None = None,
    bottom_cell_size: float = 0.005,
    describe: bool = True,
    texlet_cell_size: float = 0.01,
    texlet_min_points: int = 5,
    texlet_min_planarity: float = 0.2,
    adapt_texlet_cell: bool = True,
    viewpoint=(0.0, 0.0, 0.0),
    bins: int = 12,
    convexity: bool = True,
    object_rule: ObjectRule | None = SEGMENTATION_RULE,
    seed: int = 0,
) -> Segmentation:
    """The scene pipeline: finite points, optional voxel grid, support planes removed,
    clusters, plausible objects.

    Parameters
    ----------
    points, colors : the scene cloud, (N, 3) or organized (H, W, 3); or pass a `Cloud`
    voxel_size : float, default 0 (full resolution); with a voxel grid planes and
        clusters are found on voxel centroids and mapped back to the input points
    plane_method : "ransac" (default), "organized" or "none"
    max_planes, plane_distance, plane_threshold_range, min_plane_inliers : as
        `remove_planes` (max_planes, distance_threshold, threshold_range, min_inliers);
        max_planes is the number of planes looked for
    supports_only : bool, default True; of the planes found (largest first) remove
        only those that hold the scene up: the largest, and any other that does not
        lie over one of them. A plane most of whose inliers lie 2 cm to 60 cm above a
        support and at least 3 cm inside its outline is an object's face (a box top, a
        box front, a plane cut through several objects) and goes back to the objects;
        the floor below the table, a wall beyond its far edge and a table higher over
        the floor than an object is tall are supports (docs/algorithms.md, "Support
        planes"). False removes every plane found, as PCL's classic tabletop pipeline
        does.
    cluster_method : "supervoxel" (default; VCCS + LCCP), "euclidean" (kd-tree) or
        "organized" (connected components over the pixel grid)
    cluster_tolerance, min_cluster_size, max_cluster_size : Euclidean clustering,
        and the size bounds of every method
    supervoxel : overrides of `supervoxel_clusters` parameters, e.g. {"seed_resolution": 0.04}
    bottom_cell_size : float, default 0.005 m; objects standing on a plane lose their
        bottom to its inlier band, so band points just under an object's lowest
        visible part (projected onto the plane in cells of this size) go back to
        it; 0 disables. The cluster size bounds apply before this step.
    describe : compute texlets and the relation histogram per object (default True)
    texlet_cell_size, texlet_min_points, texlet_min_planarity, viewpoint : as `texlets`
    adapt_texlet_cell : bool, default True; `texlets`' adapt_to_spacing: the cell grows
        on sparse (e.g. downsampled) clouds. An object that still yields fewer than 2
        texlets keeps a NaN descriptor, with a warning naming the segment
    bins : relation histogram bins per axis, default 12
    convexity : bool, default True; split the relation histogram by pair convexity
        (`relation_histogram`). With the defaults each object's descriptor is then
        `describe_as(points, DEFAULT_DESCRIPTOR)` ("relations_convexity", 288-D), what
        views and models use, so the descriptors go straight to a trained model;
        False gives paper 1's plain (bins * bins,) histogram ("relations").
    object_rule : `plausibility.ObjectRule` or None, default `SEGMENTATION_RULE`; clusters
        it refuses (fragments, table edges and pieces, background, below the table) are
        not objects but go to `Segmentation.rejected` with the reason; None keeps every
        cluster
    seed : RANSAC subset seed
    """
    points, colors = _scene_cloud(points, colors)
    choice("plane_method", plane_method, {"ransac", "organized", "none"})
    choice("cluster_method", cluster_method, {"supervoxel", "euclidean", "organized"})

    params = _core.SceneParams()
    params.voxel_size = positive("voxel_size", voxel_size, allow_zero=True)
    params.plane_method = getattr(_core.PlaneMethod, plane_method)
    params.cluster_method = getattr(_core.ClusterMethod, cluster_method)
    params.ransac, params.organized = _scene_plane_params(
        max_planes, plane_distance, plane_threshold_range, min_plane_inliers, seed
    )
    params.euclidean = _cluster_params(
        cluster_tolerance,
        min_cluster_size,
        max_cluster_size,
        ("cluster_tolerance", "min_cluster_size", "max_cluster_size"),
    )
    params.supervoxel = _scene_supervoxel_params(supervoxel, params.euclidean)
    params.supports_only = flag("supports_only", supports_only)
    params.bottom_cell_size = positive("bottom_cell_size", bottom_cell_size, allow_zero=True)
    _set_descriptor_params(
        params,
        describe,
        texlet_cell_size,
        texlet_min_points,
        texlet_min_planarity,
        viewpoint,
        flag("adapt_texlet_cell", adapt_texlet_cell),
        bins,
        convexity,
    )
    if object_rule is not None and not isinstance(object_rule, ObjectRule):
        raise TypeError(f"object_rule must be an ObjectRule or None, got {object_rule!r}")
    _check_scene_layout(points, params.voxel_size, plane_method, cluster_method)

    segmentation = _segmentation(_core.segment_objects(points, colors, params), points, colors)
    if object_rule is not None:
        segmentation = _plausible(segmentation, object_rule)
    if describe:
        _warn_undescribed(segmentation.objects)
    return segmentation


def _plausible(segmentation: Segmentation, rule: ObjectRule) -> Segmentation:
    """`segmentation` with the clusters `rule` refuses moved to `rejected`."""
    kept, rejected = [], []
    for obj in segmentation.objects:
        reason = rule.reason(obj, planes=segmentation.planes)
        if reason is None:
            kept.append(obj)
        else:
            rejected.append((obj, reason))
    return Segmentation(kept, segmentation.planes, segmentation.timings_ms, rejected)


def _warn_undescribed(objects) -> None:
    """One warning per object without a descriptor: a model cannot say anything about it."""
    for k, obj in enumerate(objects):
        if obj.n_texlets < 2:
            warnings.warn(
                f"segment {k} ({len(obj.indices)} points) cannot be described: "
                f"{obj.n_texlets} surface patch(es) at a {100 * obj.texlet_cell_size:.1f} cm "
                "texlet cell, a descriptor needs 2; its descriptor is NaN",
                stacklevel=3,
            )


def _scene_cloud(points, colors):
    """The scene's validated (points, colors), from arrays or a `Cloud`."""
    from .cloud import Cloud  # late: cloud imports this package's core too

    if isinstance(points, Cloud):
        if colors is not None:
            raise ValueError("pass colours inside the Cloud or with an array, not both")
        points, colors = points.points, points.colors
    points = as_points(points)  # an all-NaN cloud is refused by the core, before any work
    return points, as_colors(colors, points)


def _scene_plane_params(max_planes, plane_distance, plane_threshold_range, min_plane_inliers, seed):
    """(RANSAC, organized) plane parameters of the scene pipeline, from its arguments."""
    ransac, organized = _core.RansacPlaneParams(), _core.OrganizedPlaneParams()
    for plane_params in (ransac, organized):
        _set_plane_limits(
            plane_params,
            max_planes,
            plane_distance,
            plane_threshold_range,
            min_plane_inliers,
            names=("max_planes", "plane_distance", "plane_threshold_range", "min_plane_inliers"),
        )
    ransac.seed = count("seed", seed, minimum=0, maximum=2**32 - 1)
    return ransac, organized


def _scene_supervoxel_params(overrides, euclidean):
    """Supervoxel parameters of the scene pipeline: `overrides` (the `supervoxel` argument) on
    the defaults, with the size bounds of the `euclidean` parameters unless overridden."""
    overrides = dict(overrides or {})
    unknown = set(overrides) - {n for n in dir(_SUPERVOXEL_DEFAULTS) if not n.startswith("_")}
    if unknown:
        raise ValueError(f"unknown supervoxel parameters: {sorted(unknown)}")
    overrides.setdefault("min_size", euclidean.min_size)
    overrides.setdefault("max_size", euclidean.max_size)
    return _supervoxel_params(**overrides)


def _set_descriptor_params(
    params, describe, cell_size, min_points, min_planarity, viewpoint, adapt, bins, convexity
) -> None:
    """Set the per-object texlet and relation-histogram parameters on the scene `params`."""
    params.describe = bool(describe)
    params.texlets = _texlet_params(
        cell_size, min_points, min_planarity, viewpoint, adapt, prefix="texlet_"
    )
    params.angle_bins = params.distance_bins = count("bins", bins, maximum=1024)
    params.convexity = flag("convexity", convexity)


def _check_scene_layout(points, voxel_size, plane_method, cluster_method) -> None:
    """Refuse a voxel grid the cloud cannot hold, or organized methods without a pixel layout."""
    organized = "organized" in (plane_method, cluster_method)
    if voxel_size > 0:
        check_grid(points, voxel_size, "voxel_size")
    if voxel_size > 0 and organized:
        raise ValueError(
            "a voxel grid discards the pixel layout: use voxel_size=0 with organized methods"
        )
    if organized and points.ndim != 3:
        raise ValueError("organized planes or clusters need an organized (H, W, 3) cloud")


def _segmentation(raw, points, colors) -> Segmentation:
    """The core's scene result as a `Segmentation`, each object with its points and colours."""
    flat_points = points.reshape(-1, 3)
    flat_colors = None if colors is None else colors.reshape(-1, 3)
    objects = [
        SegmentedObject(
            indices=o["indices"],
            points=flat_points[o["indices"]],
            colors=None if flat_colors is None else flat_colors[o["indices"]],
            properties=_properties(o["properties"]),
            descriptor=o["descriptor"],
            n_texlets=int(o["n_texlets"]),
            texlet_cell_size=float(o["texlet_cell_size"]) if o["descriptor"] is not None else None,
        )
        for o in raw["objects"]
    ]
    return Segmentation(objects, _planes(raw["planes"]), dict(raw["timings_ms"]))
