"""Bad input to every public function of affordpcl.perception and to load_cloud / save_cloud /
Cloud.

Contract (docs/architecture.md section 2): inputs are validated once, at the Python/C++
boundary; a bad argument is a ValueError or TypeError whose message names the
argument; unusual but legal layouts (strided slices, Fortran order, other real
dtypes) work and give the same result as the C-contiguous float32 copy.
Corrupt files raise OSError or ValueError and never take the interpreter down:
the risky file cases are also run in a child interpreter, which must exit
normally with the exception caught.
"""

from __future__ import annotations

import argparse
import os
import re
import struct
import subprocess
import sys
import tempfile
import textwrap
import zipfile

import numpy as np
import pytest

from affordpcl import Cloud, load_cloud, perception, save_cloud
from shapes import sample_shape

P = perception
HERE = os.path.dirname(os.path.abspath(__file__))


# --- a small valid scene: a 60 x 40 cm table plane with a box on it ------------------------------


def _scene_cloud():
    gen = np.random.default_rng(3)
    table = np.c_[gen.uniform(-0.3, 0.3, (6000, 2)), np.zeros(6000)]
    box = sample_shape("box", viewpoint=(0.0, -0.6, 0.6)).points
    points = np.concatenate([table, box]) + (0.0, 0.0, 0.9)
    colors = np.concatenate(
        [np.tile([120, 90, 60], (6000, 1)), np.tile([200, 30, 30], (len(box), 1))]
    )
    return points.astype(np.float32), colors.astype(np.uint8)


POINTS, COLORS = _scene_cloud()
OBJECT = POINTS[6000:]  # the box alone


def _organized():
    """A 40 x 50 organized cloud: a tilted plane with a bump, a hole of NaN."""
    v, u = np.mgrid[0:40, 0:50].astype(np.float64)
    x, y = (u - 25) * 0.01, (v - 20) * 0.01
    z = 1.0 + 0.3 * y + 0.05 * np.exp(-((x - 0.05) ** 2 + y**2) / 0.002)
    cloud = np.dstack([x, y, z]).astype(np.float32)
    cloud[5:8, 10:14] = np.nan
    return cloud


ORGANIZED = _organized()

# Every public entry point that takes points, with arguments that make it do real work.
POINT_FUNCTIONS = {
    "remove_planes": lambda p, **k: P.remove_planes(p, **{"min_inliers": 500, **k}),
    "euclidean_clusters": lambda p, **k: P.euclidean_clusters(p, **{"min_size": 10, **k}),
    "supervoxel_clusters": lambda p, **k: P.supervoxel_clusters(p, **{"min_size": 10, **k}),
    "texlets": lambda p, **k: P.texlets(p, **k),
    "describe": lambda p, **k: P.describe(p, **k),
    "object_properties": lambda p, **k: P.object_properties(p, **k),
    "segment_objects": lambda p, **k: P.segment_objects(
        p, **{"min_plane_inliers": 500, "min_cluster_size": 10, **k}
    ),
    "Cloud": lambda p, **k: Cloud(p, **k),
}
WITH_COLORS = (
    "supervoxel_clusters",
    "texlets",
    "describe",
    "object_properties",
    "segment_objects",
    "Cloud",
)
WITH_INDICES = (
    "remove_planes",
    "euclidean_clusters",
    "supervoxel_clusters",
    "texlets",
    "object_properties",
)


def _canon(result):
    """A comparable, nested plain form of any public result."""
    if isinstance(result, P.PlaneRemoval):
        return ("planes", [_canon(p) for p in result.planes], result.remaining.tolist())
    if isinstance(result, P.Plane):
        return (result.coefficients.tolist(), result.inliers.tolist())
    if isinstance(result, P.Texlets):
        return tuple(
            None if a is None else a.tolist()
            for a in (
                result.positions,
                result.normals,
                result.colors,
                result.planarity,
                result.counts,
            )
        )
    if isinstance(result, P.ObjectProperties):
        return sorted((k, str(v)) for k, v in result.to_dict().items())
    if isinstance(result, P.Segmentation):
        return (
            [_canon(p) for p in result.planes],
            [
                (
                    o.indices.tolist(),
                    _canon(o.properties),
                    None
                    if o.descriptor is None
                    else np.nan_to_num(o.descriptor, nan=-7.0).tolist(),
                    o.n_texlets,
                )
                for o in result.objects
            ],
        )
    if isinstance(result, Cloud):
        return (
            np.nan_to_num(result.points, nan=-7.0).tolist(),
            None if result.colors is None else result.colors.tolist(),
        )
    if isinstance(result, np.ndarray):
        return ("array", result.dtype.str, result.shape, np.nan_to_num(result, nan=-7.0).tolist())
    if isinstance(result, list):
        return [_canon(r) for r in result]
    raise AssertionError(f"unexpected result type {type(result)}")


def _call(name, points, **kwargs):
    if name == "Cloud":
        kwargs = {"colors": kwargs["colors"]} if "colors" in kwargs else {}
    return POINT_FUNCTIONS[name](points, **kwargs)


# --- the points array ----------------------------------------------------------------------------

BAD_POINT_ARRAYS = {
    "empty": (np.zeros((0, 3), np.float32), ValueError, "points"),
    "empty_organized": (np.zeros((0, 5, 3), np.float32), ValueError, "points"),
    "shape_N2": (np.zeros((10, 2), np.float32), ValueError, r"points must have shape"),
    "shape_N31": (np.zeros((10, 3, 1), np.float32), ValueError, r"points must have shape"),
    "shape_1d": (np.zeros(9, np.float32), ValueError, r"points must have shape"),
    "shape_scalar": (np.float32(1.0), ValueError, r"points must have shape"),
    "shape_4d": (np.zeros((2, 3, 4, 3), np.float32), ValueError, r"points must have shape"),
    "strings": (np.array([["a", "b", "c"]] * 4), TypeError, r"points must be a real numeric array"),
    "object": (
        np.array([[1, 2, None]] * 4, dtype=object),
        TypeError,
        r"points must be a real numeric",
    ),
    "complex": (np.zeros((4, 3), complex), TypeError, r"points must be a real numeric array"),
    "bool": (np.zeros((4, 3), bool), TypeError, r"points must be a real numeric array"),
    "inf": (
        np.array([[0, 0, 1], [np.inf, 0, 1], [0, 1, 1], [1, 1, 1]], np.float32),
        ValueError,
        "infinite",
    ),
    "minus_inf": (np.array([[0, 0, -np.inf]] * 4), ValueError, "infinite"),
    "overflow_to_inf": (np.array([[0, 0, 1e300]] * 4), ValueError, "infinite"),
    "ragged_list": (
        [[0, 0, 0], [1, 1]],
        (ValueError, TypeError),
        "points|shape|sequence|inhomogeneous",
    ),
    "none": (None, (TypeError, ValueError), "points"),
}


@pytest.mark.parametrize("case", list(BAD_POINT_ARRAYS))
@pytest.mark.parametrize("function", list(POINT_FUNCTIONS))
def test_bad_point_arrays(function, case):
    points, error, match = BAD_POINT_ARRAYS[case]
    with pytest.raises(error, match=match):
        _call(function, points)


@pytest.mark.parametrize("function", [f for f in POINT_FUNCTIONS if f != "Cloud"])
@pytest.mark.parametrize("organized", [False, True], ids=["flat", "organized"])
def test_all_nan_points(function, organized):
    points = np.full((20, 30, 3) if organized else (50, 3), np.nan, np.float32)
    with pytest.raises(ValueError, match="finite"):
        _call(function, points)


def test_all_nan_cloud_is_a_valid_cloud():
    """A frame where nothing was in range is still a frame."""
    cloud = Cloud(np.full((4, 5, 3), np.nan))
    assert cloud.organized and np.isnan(cloud.points).all()


# Single points (and two): a result or a clear ValueError, nothing else.
SINGLE_POINT_OUTCOMES = {
    "remove_planes": lambda r: r.planes == [] and r.remaining.tolist() == [0],
    "euclidean_clusters": lambda r: [c.tolist() for c in r] in ([], [[0]]),
    "supervoxel_clusters": lambda r: [c.tolist() for c in r] in ([], [[0]]),
    "texlets": lambda r: len(r) == 0,
    "describe": ValueError,
    "object_properties": ValueError,
    "segment_objects": lambda r: r.objects == [] and r.planes == [],
    "Cloud": lambda r: len(r) == 1,
}


@pytest.mark.parametrize("function", list(POINT_FUNCTIONS))
def test_single_point(function):
    point = np.array([[0.1, 0.2, 1.0]], np.float32)
    expected = SINGLE_POINT_OUTCOMES[function]
    if expected is ValueError:
        with pytest.raises(ValueError, match="texlet|points"):
            _call(function, point)
    else:
        assert expected(_call(function, point))


def test_single_point_with_size_one_clusters():
    point = np.array([[0.1, 0.2, 1.0]], np.float32)
    assert [c.tolist() for c in P.euclidean_clusters(point, min_size=1)] == [[0]]
    result = P.supervoxel_clusters(point, min_size=1)
    assert all(c.tolist() == [0] for c in result)


@pytest.mark.parametrize("function", list(POINT_FUNCTIONS))
def test_integer_points_are_accepted(function):
    """Integer coordinates (e.g. millimetres) are real numbers: converted once, not refused."""
    points = np.arange(30, dtype=np.int64).reshape(10, 3)
    if function in ("describe",):
        with pytest.raises(ValueError, match="texlet"):
            _call(function, points)
    else:
        _call(function, points)


def test_lists_are_accepted():
    as_list = OBJECT.tolist()
    np.testing.assert_array_equal(P.describe(as_list), P.describe(OBJECT))


# --- non-contiguous layouts must work and agree with the contiguous copy -------------------------


def _strided_rows(a):
    big = np.zeros((2 * len(a),) + a.shape[1:], a.dtype)
    big[::2] = a
    return big[::2]


def _strided_columns(a):
    big = np.zeros(a.shape[:-1] + (6,), a.dtype)
    big[..., ::2] = a
    return big[..., ::2]


def _reversed_twice(a):
    return a[::-1][::-1]  # a view with negative-then-positive strides (not a copy)


LAYOUTS = {
    "row_step": _strided_rows,
    "column_step": _strided_columns,
    "fortran": np.asfortranarray,
    "negative_stride": lambda a: np.ascontiguousarray(a[::-1])[::-1],
    "float64": lambda a: a.astype(np.float64),
}


@pytest.mark.parametrize("layout", list(LAYOUTS))
@pytest.mark.parametrize("function", list(POINT_FUNCTIONS))
def test_non_contiguous_points_give_the_same_result(function, layout):
    points = OBJECT if function in ("texlets", "describe", "object_properties") else POINTS
    transformed = LAYOUTS[layout](points)
    if layout != "float64":
        assert not transformed.flags.c_contiguous
    np.testing.assert_array_equal(transformed, points)
    assert _canon(_call(function, transformed)) == _canon(_call(function, points))


@pytest.mark.parametrize("layout", ["fortran", "column_step", "transposed_copy"])
def test_non_contiguous_organized_clouds_give_the_same_result(layout):
    transform = LAYOUTS.get(layout) or (lambda a: a.transpose(1, 0, 2).copy().transpose(1, 0, 2))
    cloud = transform(ORGANIZED)
    assert not cloud.flags.c_contiguous
    calls = [
        lambda c: P.remove_planes(c, method="organized", min_inliers=100),
        lambda c: P.euclidean_clusters(c, method="organized", min_size=10),
        lambda c: P.segment_objects(
            c,
            plane_method="organized",
            cluster_method="organized",
            min_plane_inliers=100,
            min_cluster_size=10,
        ),
        lambda c: Cloud(c),
    ]
    for call in calls:
        assert _canon(call(cloud)) == _canon(call(ORGANIZED))


@pytest.mark.parametrize("layout", ["row_step", "column_step", "fortran"])
@pytest.mark.parametrize("function", WITH_COLORS)
def test_non_contiguous_colours_give_the_same_result(function, layout):
    points, colors = (
        (OBJECT, COLORS[6000:])
        if function in ("texlets", "describe", "object_properties")
        else (POINTS, COLORS)
    )
    transformed = LAYOUTS[layout](colors)
    assert not transformed.flags.c_contiguous
    assert _canon(_call(function, points, colors=transformed)) == _canon(
        _call(function, points, colors=colors)
    )


@pytest.mark.parametrize("function", WITH_INDICES)
def test_non_contiguous_indices_give_the_same_result(function):
    indices = np.arange(0, len(POINTS), 1, dtype=np.int64)
    strided = _strided_rows(indices)
    assert not strided.flags.c_contiguous
    kwargs = {"indices": indices}
    a = _call(function, POINTS, **kwargs)
    b = _call(function, POINTS, indices=strided)
    assert _canon(a) == _canon(b)
    c = _call(function, POINTS, indices=indices.astype(np.int32))
    assert _canon(a) == _canon(c)


# --- colours -------------------------------------------------------------------------------------

BAD_COLORS = {
    "wrong_length": (np.zeros((5, 3), np.uint8), ValueError, "colors must have the shape"),
    "wrong_width": (np.zeros((len(POINTS), 4), np.uint8), ValueError, "colors must have the shape"),
    "flat_vs_organized": (
        np.zeros((len(POINTS) * 3,), np.uint8),
        ValueError,
        "colors must have the shape",
    ),
    "float": (np.zeros((len(POINTS), 3), np.float32), TypeError, "colors must be uint8"),
    "strings": (np.full((len(POINTS), 3), "a"), TypeError, "colors must be uint8"),
    "object": (np.full((len(POINTS), 3), None, dtype=object), TypeError, "colors must be uint8"),
    "bool": (np.zeros((len(POINTS), 3), bool), TypeError, "colors must be uint8"),
    "out_of_range": (
        np.full((len(POINTS), 3), 256, np.int64),
        ValueError,
        "colors must lie in 0-255",
    ),
    "negative": (np.full((len(POINTS), 3), -1, np.int16), ValueError, "colors must lie in 0-255"),
}


@pytest.mark.parametrize("case", list(BAD_COLORS))
@pytest.mark.parametrize("function", WITH_COLORS)
def test_bad_colours(function, case):
    colors, error, match = BAD_COLORS[case]
    with pytest.raises(error, match=match):
        _call(function, POINTS, colors=colors)


@pytest.mark.parametrize("function", WITH_COLORS)
def test_integer_colours_in_range_are_accepted(function):
    points, colors = (
        (OBJECT, COLORS[6000:])
        if function in ("texlets", "describe", "object_properties")
        else (POINTS, COLORS)
    )
    wide = colors.astype(np.int64)
    assert _canon(_call(function, points, colors=wide)) == _canon(
        _call(function, points, colors=colors)
    )


# --- indices -------------------------------------------------------------------------------------

BAD_INDICES = {
    "two_d": (np.zeros((2, 2), np.int64), ValueError, "indices must be one-dimensional"),
    "float": (np.array([0.0, 1.0, 2.0]), TypeError, "indices must be integers"),
    "strings": (np.array(["0", "1"]), TypeError, "indices must be integers"),
    "bool_mask": (np.ones(len(POINTS), bool), TypeError, "indices must be integers"),
    "too_large": (np.array([0, len(POINTS)]), ValueError, r"indices must lie in \[0, "),
    "negative": (np.array([-1, 0, 1]), ValueError, r"indices must lie in \[0, "),
    "huge": (np.array([2**40]), ValueError, r"indices must lie in \[0, "),
}


@pytest.mark.parametrize("case", list(BAD_INDICES))
@pytest.mark.parametrize("function", WITH_INDICES)
def test_bad_indices(function, case):
    indices, error, match = BAD_INDICES[case]
    with pytest.raises(error, match=match):
        _call(function, POINTS, indices=indices)


def test_clusters_refuse_indices_of_non_finite_points():
    points = POINTS.copy()
    points[3] = np.nan
    for call in (
        lambda: P.euclidean_clusters(points, np.arange(10)),
        lambda: P.supervoxel_clusters(points, indices=np.arange(10)),
    ):
        with pytest.raises(ValueError, match="indices"):
            call()


def test_remove_planes_refuses_or_skips_indices_of_non_finite_points():
    """Its documented output: 'remaining: finite points in no plane'."""
    points = POINTS.copy()
    points[:100] = np.nan
    try:
        result = P.remove_planes(points, indices=np.arange(len(points)), min_inliers=500)
    except ValueError as error:
        assert "indices" in str(error)
        return
    assert np.isfinite(points[result.remaining]).all(), "non-finite points returned as remaining"


def test_organized_methods_refuse_indices_and_flat_clouds():
    with pytest.raises(ValueError, match="indices"):
        P.remove_planes(ORGANIZED, method="organized", indices=np.arange(10))
    with pytest.raises(ValueError, match="organized"):
        P.remove_planes(POINTS, method="organized")
    with pytest.raises(ValueError, match="organized"):
        P.euclidean_clusters(POINTS, method="organized")
    for kwargs in ({"plane_method": "organized"}, {"cluster_method": "organized"}):
        with pytest.raises(ValueError, match="organized"):
            P.segment_objects(POINTS, **kwargs)
    with pytest.raises(ValueError, match="voxel"):
        P.segment_objects(ORGANIZED, plane_method="organized", voxel_size=0.01)


# --- absurd parameters ---------------------------------------------------------------------------

NAN, INF = float("nan"), float("inf")


def _bad(function, argument, value, error=ValueError, match=None, points=None):
    return pytest.param(
        function,
        argument,
        value,
        error,
        match or argument,
        points,
        id=f"{function}-{argument}={value!r}"[:80],
    )


BAD_PARAMETERS = [
    # remove_planes
    _bad("remove_planes", "method", "ransack"),
    _bad("remove_planes", "method", None),
    *[
        _bad("remove_planes", "distance_threshold", v)
        for v in (-0.01, 0.0, NAN, INF, "0.01", True, None)
    ],
    *[_bad("remove_planes", "max_planes", v) for v in (-1, 2.0, True, "2", None, 2**40)],
    *[_bad("remove_planes", "min_inliers", v) for v in (2, 0, -5, 100.5, False)],
    *[_bad("remove_planes", "max_iterations", v) for v in (0, -1, 1.5, True)],
    *[_bad("remove_planes", "sample_size", v) for v in (2, 0, True)],
    *[_bad("remove_planes", "seed", v) for v in (-1, 2**32, 1.0, True)],
    *[_bad("remove_planes", "threshold_range", v) for v in (-1.0, NAN, INF)],
    *[_bad("remove_planes", "angular_threshold", v, points=ORGANIZED) for v in (0.0, -0.1, NAN)],
    # euclidean_clusters
    *[
        _bad("euclidean_clusters", "tolerance", v)
        for v in (-0.02, 0.0, NAN, INF, "0.02", True, None)
    ],
    *[_bad("euclidean_clusters", "min_size", v) for v in (0, -1, 1.5, True, None)],
    _bad("euclidean_clusters", "max_size", 5),  # < min_size (10)
    _bad("euclidean_clusters", "max_size", 0),
    _bad("euclidean_clusters", "max_size", 10.0),
    _bad("euclidean_clusters", "method", "octree"),
    # supervoxel_clusters
    *[_bad("supervoxel_clusters", "voxel_resolution", v) for v in (0.0, -0.006, NAN, INF, True)],
    _bad("supervoxel_clusters", "seed_resolution", 0.001),  # <= voxel_resolution
    _bad("supervoxel_clusters", "seed_resolution", NAN),
    *[
        _bad("supervoxel_clusters", name, -1.0)
        for name in (
            "color_importance",
            "spatial_importance",
            "normal_importance",
            "concavity_tolerance",
        )
    ],
    _bad("supervoxel_clusters", "smoothness_threshold", NAN),
    _bad("supervoxel_clusters", "min_size", 0),
    _bad("supervoxel_clusters", "min_size", True),
    _bad("supervoxel_clusters", "max_size", 5),  # < min_size (10)
    _bad("supervoxel_clusters", "voxel_resolution", 1e39),  # overflows float32 to inf
    # texlets / describe
    *[
        _bad(f, "cell_size", v)
        for f in ("texlets", "describe")
        for v in (0.0, -0.01, NAN, INF, "1cm", True)
    ],
    *[_bad(f, "min_points", v) for f in ("texlets", "describe") for v in (2, 0, -1, 5.0, True)],
    *[_bad(f, "min_planarity", v) for f in ("texlets", "describe") for v in (-0.1, 1.5, NAN, True)],
    *[
        _bad(f, "viewpoint", v)
        for f in ("texlets", "describe")
        for v in ((0.0, 0.0), (0.0, 0.0, 0.0, 1.0), (NAN, 0.0, 0.0), (INF, 0.0, 0.0), "abc", None)
    ],
    *[_bad("describe", "bins", v) for v in (0, -1, 1025, 10**9, 12.0, True, "12")],
    # object_properties
    *[_bad("object_properties", "area_cell_size", v) for v in (0.0, -0.005, NAN, INF, True)],
    # segment_objects
    *[_bad("segment_objects", "voxel_size", v) for v in (-0.01, NAN, INF, True)],
    _bad("segment_objects", "plane_method", "ransack"),
    _bad("segment_objects", "cluster_method", "kdtree"),
    *[_bad("segment_objects", "max_planes", v) for v in (-1, True)],
    *[_bad("segment_objects", "plane_distance", v) for v in (0.0, NAN)],
    _bad("segment_objects", "min_plane_inliers", 2),
    *[_bad("segment_objects", "cluster_tolerance", v) for v in (-0.02, 0.0, NAN)],
    *[_bad("segment_objects", "min_cluster_size", v) for v in (0, True)],
    _bad("segment_objects", "max_cluster_size", 5),  # < min_cluster_size (10)
    *[_bad("segment_objects", "texlet_cell_size", v) for v in (0.0, NAN)],
    _bad("segment_objects", "texlet_min_points", 2),
    _bad("segment_objects", "texlet_min_planarity", 2.0),
    _bad("segment_objects", "viewpoint", (1.0, 2.0)),
    *[_bad("segment_objects", "bins", v) for v in (0, 2000, True)],
    _bad("segment_objects", "seed", -1),
    _bad("segment_objects", "supervoxel", {"seed_resolutoin": 0.04}, match="seed_resolutoin"),
    _bad("segment_objects", "supervoxel", {"min_size": True}, match="min_size"),
    _bad("segment_objects", "supervoxel", {"voxel_resolution": -1.0}, match="voxel_resolution"),
]


@pytest.mark.parametrize("function, argument, value, error, match, points", BAD_PARAMETERS)
def test_absurd_parameters_name_the_argument(function, argument, value, error, match, points):
    points = POINTS if points is None else points
    kwargs = {argument: value}
    if function == "remove_planes" and argument == "angular_threshold":
        kwargs["method"] = "organized"
    if function in ("texlets", "describe", "object_properties"):
        points = OBJECT
    with pytest.raises(error, match=match):
        _call(function, points, **kwargs)


def test_huge_but_legal_parameters_work():
    """Big values that are still meaningful give a result, not an error or a hang."""
    assert len(P.remove_planes(POINTS, min_inliers=500, max_planes=2**31 - 1).planes) >= 1
    assert len(P.remove_planes(POINTS, min_inliers=500, max_iterations=100_000).planes) >= 1
    assert len(P.remove_planes(POINTS, min_inliers=500, sample_size=2**31 - 1).planes) >= 1
    assert len(P.euclidean_clusters(POINTS, tolerance=1000.0, min_size=1)) == 1
    assert P.euclidean_clusters(POINTS, min_size=2**31 - 1) == []
    assert len(P.texlets(OBJECT, cell_size=10.0, min_points=3)) <= 1
    h = P.describe(OBJECT, bins=1024)
    assert h.shape == (1024 * 1024,) and h.sum() == pytest.approx(1.0, abs=1e-4)
    assert P.segment_objects(POINTS, voxel_size=100.0, min_cluster_size=1).objects is not None


def test_numpy_scalars_are_accepted_as_parameters():
    a = P.euclidean_clusters(POINTS, tolerance=np.float32(0.02), min_size=np.int64(10))
    b = P.euclidean_clusters(POINTS, tolerance=0.02, min_size=10)
    assert _canon(a) == _canon(b)
    assert _canon(P.describe(OBJECT, bins=np.int16(12))) == _canon(P.describe(OBJECT))


@pytest.mark.parametrize(
    "function, argument, value",
    [
        ("texlets", "cell_size", 1e-9),
        ("describe", "cell_size", 1e-9),
        ("object_properties", "area_cell_size", 1e-9),
        ("segment_objects", "voxel_size", 1e-9),
    ],
)
def test_cell_sizes_too_small_for_the_cloud_name_the_argument(function, argument, value):
    """More than 2^20 cells along an axis is refused; the message should say which size is
    too small."""
    points = OBJECT if function != "segment_objects" else POINTS
    with pytest.raises(ValueError, match=argument):
        _call(function, points, **{argument: value})


def test_min_size_larger_than_max_size():
    for call, match in (
        (lambda: P.euclidean_clusters(POINTS, min_size=100, max_size=10), "max_size"),
        (lambda: P.supervoxel_clusters(POINTS, min_size=100, max_size=10), "max_size"),
        (
            lambda: P.segment_objects(POINTS, min_cluster_size=100, max_cluster_size=10),
            "max_cluster_size",
        ),
    ):
        with pytest.raises(ValueError, match=match):
            call()


# --- relation_histogram's own inputs -------------------------------------------------------------

K = 10
GOOD_POS = np.random.default_rng(0).normal(size=(K, 3))
GOOD_NRM = GOOD_POS / np.linalg.norm(GOOD_POS, axis=1, keepdims=True)

BAD_HISTOGRAM_INPUTS = {
    "positions_N2": (np.zeros((K, 2)), GOOD_NRM, ValueError, r"positions must have shape \(K, 3\)"),
    "positions_1d": (np.zeros(3 * K), GOOD_NRM, ValueError, "positions must have shape"),
    "positions_N31": (np.zeros((K, 3, 1)), GOOD_NRM, ValueError, "positions must have shape"),
    "positions_strings": (
        np.full((K, 3), "a"),
        GOOD_NRM,
        TypeError,
        "positions must be a real numeric",
    ),
    "positions_object": (np.full((K, 3), None, dtype=object), GOOD_NRM, TypeError, "positions"),
    "positions_complex": (np.zeros((K, 3), complex), GOOD_NRM, TypeError, "positions"),
    "normals_strings": (
        GOOD_POS,
        np.full((K, 3), "a"),
        TypeError,
        "normals must be a real numeric",
    ),
    "normals_shape": (GOOD_POS, GOOD_NRM[:-1], ValueError, "normals must have the shape"),
    "normals_N2": (GOOD_POS, GOOD_NRM[:, :2], ValueError, "normals must have shape"),
    "normals_missing": (GOOD_POS, None, ValueError, "normals"),
    "one_texlet": (GOOD_POS[:1], GOOD_NRM[:1], ValueError, "at least 2 texlets"),
    "no_texlets": (np.zeros((0, 3)), np.zeros((0, 3)), ValueError, "at least 2 texlets"),
    "nan_position": (np.r_[GOOD_POS[:-1], [[np.nan, 0, 0]]], GOOD_NRM, ValueError, "finite"),
    "inf_normal": (GOOD_POS, np.r_[GOOD_NRM[:-1], [[np.inf, 0, 0]]], ValueError, "finite"),
    "overflowing_position": (np.r_[GOOD_POS[:-1], [[1e300, 0, 0]]], GOOD_NRM, ValueError, "finite"),
}


@pytest.mark.parametrize("case", list(BAD_HISTOGRAM_INPUTS))
def test_relation_histogram_bad_inputs(case):
    positions, normals, error, match = BAD_HISTOGRAM_INPUTS[case]
    with pytest.raises(error, match=match):
        P.relation_histogram(positions, normals)


@pytest.mark.parametrize(
    "bins", [0, -1, 1025, 2**31, 2**70, 12.0, 12.5, True, False, "12", None, NAN]
)
def test_relation_histogram_bad_bins(bins):
    with pytest.raises((ValueError, TypeError), match="bins"):
        P.relation_histogram(GOOD_POS, GOOD_NRM, bins=bins)


def test_relation_histogram_texlets_and_normals_together():
    patches = P.texlets(OBJECT)
    with pytest.raises(ValueError, match="not both"):
        P.relation_histogram(patches, patches.normals)


@pytest.mark.parametrize("layout", ["row_step", "column_step", "fortran", "negative_stride"])
def test_relation_histogram_non_contiguous(layout):
    transform = LAYOUTS[layout]
    a = P.relation_histogram(transform(GOOD_POS), transform(GOOD_NRM))
    b = P.relation_histogram(GOOD_POS, GOOD_NRM)
    np.testing.assert_array_equal(a, b)
    c = P.relation_histogram(GOOD_POS.astype(np.float32), GOOD_NRM.astype(np.float32))
    np.testing.assert_array_equal(b, c)


def test_relation_histogram_degenerate_but_valid_inputs():
    """Coincident texlets, zero normals: odd, but finite; a normalised histogram comes back."""
    h = P.relation_histogram(np.zeros((5, 3)), np.tile([0.0, 0.0, 1.0], (5, 1)))
    assert h.sum() == pytest.approx(1.0)
    h = P.relation_histogram(GOOD_POS, np.zeros((K, 3)))
    assert h.sum() == pytest.approx(1.0)


# --- Cloud ---------------------------------------------------------------------------------------


def test_cloud_colours_must_match_the_points():
    with pytest.raises(ValueError, match="colors"):
        Cloud(np.zeros((4, 5, 3)), np.zeros((20, 3), np.uint8))
    with pytest.raises(TypeError, match="colors"):
        Cloud(np.zeros((4, 3)), np.zeros((4, 3)))


# --- files ---------------------------------------------------------------------------------------


def _valid_files(directory):
    gen = np.random.default_rng(1)
    cloud = Cloud(
        gen.uniform(-1, 1, (300, 3)).astype(np.float32),
        gen.integers(0, 256, (300, 3), dtype=np.uint8),
    )
    paths = {}
    for name, binary in (
        ("binary.pcd", True),
        ("ascii.pcd", False),
        ("binary.ply", True),
        ("ascii.ply", False),
    ):
        paths[name] = os.path.join(directory, name)
        save_cloud(paths[name], cloud, binary=binary)
    return paths


def _write(directory, name, data):
    path = os.path.join(directory, name)
    with open(path, "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())
    return path


def _bad_files(directory):
    """name -> path of a corrupt file (each must raise OSError or ValueError on load)."""
    valid = _valid_files(directory)
    raw = {name: open(path, "rb").read() for name, path in valid.items()}
    gen = np.random.default_rng(2)
    garbage = gen.integers(0, 256, 4096, dtype=np.uint8).tobytes()
    files = {}
    for ext in ("pcd", "ply", "npz", "npy"):
        files[f"empty.{ext}"] = _write(directory, f"empty.{ext}", b"")
        files[f"garbage.{ext}"] = _write(directory, f"garbage.{ext}", garbage)
        files[f"text.{ext}"] = _write(
            directory, f"text.{ext}", "hello, I am not a point cloud\n" * 3
        )
    for name, data in raw.items():
        kind = name.replace(".", "_")
        for fraction in (0.3, 0.9, 0.999):
            files[f"truncated{fraction}_{kind}"] = _write(
                directory, f"t{fraction}_{name}", data[: int(len(data) * fraction)]
            )
        header_end = data.find(b"DATA") if name.endswith("pcd") else data.find(b"end_header")
        files[f"header_cut_{kind}"] = _write(directory, f"h_{name}", data[: header_end // 2])
        files[f"header_only_{kind}"] = _write(
            directory, f"ho_{name}", data[: data.find(b"\n", header_end) + 1]
        )
        if name.endswith("pcd"):
            more = data.replace(b"WIDTH 300", b"WIDTH 600").replace(b"POINTS 300", b"POINTS 600")
            huge = data.replace(b"WIDTH 300", b"WIDTH 4000000000").replace(
                b"POINTS 300", b"POINTS 4000000000"
            )
            negative = data.replace(b"WIDTH 300", b"WIDTH -3").replace(b"POINTS 300", b"POINTS -3")
            files[f"negative_{kind}"] = _write(directory, f"neg_{name}", negative)
        else:
            more = data.replace(b"element vertex 300", b"element vertex 600")
            huge = data.replace(b"element vertex 300", b"element vertex 4000000000")
        files[f"more_points_{kind}"] = _write(directory, f"more_{name}", more)
        files[f"huge_count_{kind}"] = _write(directory, f"huge_{name}", huge)
        files[f"garbage_body_{kind}"] = _write(
            directory, f"gb_{name}", data[: data.find(b"\n", header_end) + 1] + garbage
        )
    header = (
        "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
        "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\n"
    )
    files["pcd_words_as_numbers"] = _write(
        directory, "words.pcd", header + "DATA ascii\na b c\nd e f\n"
    )
    files["pcd_short_rows"] = _write(directory, "short_rows.pcd", header + "DATA ascii\n1\n2\n")
    files["pcd_no_xyz"] = _write(
        directory,
        "noxyz.pcd",
        header.replace("FIELDS x y z", "FIELDS a b c") + "DATA ascii\n1 2 3\n4 5 6\n",
    )
    files["pcd_zero_points"] = _write(
        directory,
        "zero.pcd",
        header.replace("WIDTH 2", "WIDTH 0").replace("POINTS 2", "POINTS 0") + "DATA ascii\n",
    )
    files["pcd_compressed_garbage"] = _write(
        directory, "comp.pcd", (header + "DATA binary_compressed\n").encode() + garbage[:64]
    )
    files["pcd_bad_size"] = _write(
        directory,
        "size.pcd",
        header.replace("SIZE 4 4 4", "SIZE 3 3 3") + "DATA ascii\n1 2 3\n4 5 6\n",
    )
    files["ply_words_as_numbers"] = _write(
        directory,
        "words.ply",
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
        "property float y\nproperty float z\nend_header\na b c\nd e f\n",
    )
    files["ply_no_xyz"] = _write(
        directory,
        "noxyz.ply",
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float a\nend_header\n1\n",
    )
    # numpy: pickled object arrays must be refused (allow_pickle=False), and wrong contents.
    np.savez(
        os.path.join(directory, "pickled.npz"), points=np.array([{"evil": 1}, None], dtype=object)
    )
    files["pickled_npz"] = os.path.join(directory, "pickled.npz")
    np.save(
        os.path.join(directory, "pickled.npy"),
        np.array([{"evil": 1}], dtype=object),
        allow_pickle=True,
    )
    files["pickled_npy"] = os.path.join(directory, "pickled.npy")
    np.savez(os.path.join(directory, "no_points.npz"), colors=np.zeros((3, 3), np.uint8))
    files["npz_without_points"] = os.path.join(directory, "no_points.npz")
    np.savez(os.path.join(directory, "bad_shape.npz"), points=np.zeros((4, 2)))
    files["npz_bad_shape"] = os.path.join(directory, "bad_shape.npz")
    np.savez(
        os.path.join(directory, "float_colors.npz"),
        points=np.zeros((4, 3)),
        colors=np.zeros((4, 3)),
    )
    files["npz_float_colours"] = os.path.join(directory, "float_colors.npz")
    np.savez(os.path.join(directory, "string_points.npz"), points=np.full((4, 3), "x"))
    files["npz_string_points"] = os.path.join(directory, "string_points.npz")
    np.save(os.path.join(directory, "bad_shape.npy"), np.zeros((4, 2)))
    files["npy_bad_shape"] = os.path.join(directory, "bad_shape.npy")
    data = raw["binary.pcd"]
    files["npz_that_is_a_pcd"] = _write(directory, "really_pcd.npz", data)
    files["pcd_that_is_a_ply"] = _write(directory, "really_ply.pcd", raw["binary.ply"])
    return files


@pytest.fixture(scope="module")
def bad_files(tmp_path_factory):
    return _bad_files(str(tmp_path_factory.mktemp("bad_files")))


# The case names, for parametrisation (building the files needs a directory: a throw-away one).
with tempfile.TemporaryDirectory() as _directory:
    BAD_FILE_NAMES = sorted(_bad_files(_directory))


@pytest.mark.parametrize("name", BAD_FILE_NAMES)
def test_corrupt_files_raise_a_clear_error(bad_files, name):
    path = bad_files[name]
    with pytest.raises((OSError, ValueError)) as error:
        load_cloud(path)
    message = str(error.value)
    # Clear: names the file, or (for well-formed numpy files with bad contents) the bad array.
    assert os.path.basename(path) in message or (
        name.startswith("np") and re.search("points|colors", message)
    ), f"the message should name the file: {message!r}"


def test_pickled_arrays_are_refused_not_unpickled(bad_files):
    for name in ("pickled_npz", "pickled_npy"):
        with pytest.raises(ValueError, match="pickle"):
            load_cloud(bad_files[name])


def test_missing_file():
    with pytest.raises(FileNotFoundError, match="no_such_file.pcd"):
        load_cloud("/nonexistent/dir/no_such_file.pcd")


def test_directory_instead_of_file(tmp_path):
    (tmp_path / "cloud.pcd").mkdir()
    with pytest.raises(OSError, match="directory"):
        load_cloud(tmp_path / "cloud.pcd")


@pytest.mark.parametrize("name", ["cloud.xyz", "cloud", "cloud.pcd.gz", "cloud.obj"])
def test_unknown_extension(tmp_path, name):
    path = tmp_path / name
    path.write_bytes(b"0 0 0\n")
    with pytest.raises(ValueError, match="unknown cloud format|expected .pcd"):
        load_cloud(path)
    with pytest.raises(ValueError, match="cannot write|use .pcd"):
        save_cloud(path, Cloud(np.zeros((3, 3))))


def test_load_cloud_path_of_wrong_type():
    with pytest.raises(TypeError):
        load_cloud(12345)
    with pytest.raises(TypeError):
        load_cloud(None)


def test_save_cloud_needs_a_cloud(tmp_path):
    with pytest.raises(TypeError, match="Cloud"):
        save_cloud(tmp_path / "x.pcd", np.zeros((3, 3), np.float32))


def test_save_cloud_into_a_missing_directory(tmp_path):
    for name in ("x.pcd", "x.ply", "x.npz"):
        with pytest.raises(OSError):
            save_cloud(tmp_path / "missing" / name, Cloud(np.zeros((3, 3))))


def test_save_then_load_of_a_cloud_with_no_finite_points(tmp_path):
    cloud = Cloud(np.full((2, 3, 3), np.nan))
    for name in ("nan.pcd", "nan.npz"):
        save_cloud(tmp_path / name, cloud)
        loaded = load_cloud(tmp_path / name)
        assert loaded.points.shape == (2, 3, 3) and np.isnan(loaded.points).all()


# --- the same risky cases in a child interpreter: it must survive ---------------------------------


def _run_child(code: str, timeout: float = 60.0):
    """Run code in a fresh interpreter that imports the same affordpcl as this one."""
    import affordpcl

    package_root = os.path.dirname(os.path.dirname(os.path.abspath(affordpcl.__file__)))
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [package_root] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p]
    )
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
        cwd=HERE,
    )


def test_corrupt_files_in_a_child_interpreter(bad_files):
    """Every corrupt file, loaded in one child: each raises, and the child lives on to exit 0."""
    code = f"""
        import sys
        from affordpcl import load_cloud
        files = {dict(bad_files)!r}
        for name, path in sorted(files.items()):
            print("loading", name, flush=True)
            try:
                load_cloud(path)
            except Exception as error:  # the exception types are checked in-process above
                print("caught", name, type(error).__name__, flush=True)
            else:
                print("LOADED", name, flush=True)
        print("survived")
    """
    result = _run_child(code, timeout=120)
    last = [line for line in result.stdout.splitlines() if line.startswith("loading")][-1:]
    assert result.returncode == 0, (
        f"child died with code {result.returncode} while {last}; stderr: {result.stderr[-500:]}"
    )
    assert result.stdout.rstrip().endswith("survived")
    loaded = [line for line in result.stdout.splitlines() if line.startswith("LOADED")]
    assert not loaded, f"corrupt files loaded without error: {loaded}"


CRASH_CANDIDATES = {
    # Each entry runs in its own child: a bad argument -> a ValueError, never a signal.
    "organized_planes_on_a_9x9_cloud": (
        "P.remove_planes(np.random.default_rng(0).uniform(0, 1, (9, 9, 3)), method='organized', "
        "min_inliers=3)"
    ),
    "organized_planes_on_a_2x100_cloud": (
        "P.remove_planes(np.random.default_rng(0).uniform(0, 1, (2, 100, 3)), method='organized', "
        "min_inliers=3)"
    ),
    "organized_planes_on_a_100x3_cloud": (
        "P.remove_planes(np.random.default_rng(0).uniform(0, 1, (100, 3, 3)), method='organized', "
        "min_inliers=3)"
    ),
    "segment_objects_organized_planes_on_a_5x5_cloud": (
        "P.segment_objects(np.random.default_rng(0).uniform(0, 1, (5, 5, 3)), "
        "plane_method='organized', min_plane_inliers=3)"
    ),
    "supervoxels_over_10000_km": (
        "x = np.random.default_rng(0).uniform(0, 1, (200, 3)); x[0] = (1e7, 0, 0); "
        "P.supervoxel_clusters(x, min_size=1)"
    ),
    "supervoxels_of_two_points_1e30_m_away": (
        "P.supervoxel_clusters(np.array([[1e30, 0.0, 1.0], [1e30, 0.001, 1.0]]), min_size=1)"
    ),
    "supervoxels_over_1e30_m": (
        "P.supervoxel_clusters(np.random.default_rng(0).uniform(-1e30, 1e30, (200, 3)), min_size=1)"
    ),
    "segment_objects_supervoxels_over_1e30_m": (
        "P.segment_objects(np.random.default_rng(0).uniform(-1e30, 1e30, (300, 3)), "
        "plane_method='none', min_cluster_size=1)"
    ),
    "supervoxels_with_a_seed_resolution_beyond_float32": (
        "P.supervoxel_clusters(np.random.default_rng(0).uniform(0, 0.3, (500, 3)), "
        "seed_resolution=1e39)"
    ),
    "segment_objects_with_a_seed_resolution_beyond_float32": (
        "P.segment_objects(np.random.default_rng(0).uniform(0, 0.3, (500, 3)), "
        "plane_method='none', supervoxel={'seed_resolution': 1e39})"
    ),
    "relation_histogram_of_texlets_2e19_m_apart": (
        "P.relation_histogram([[0, 0, 0], [2e19, 0, 0]], [[0, 0, 1], [0, 0, 1]])"
    ),
    "describe_an_object_1e20_m_wide": (
        "P.describe(np.random.default_rng(0).uniform(-1e20, 1e20, (3000, 3)), cell_size=1e19, "
        "min_points=3, min_planarity=0)"
    ),
    "texlets_over_1e38_m": "P.texlets(np.random.default_rng(0).uniform(-3e38, 3e38, (100, 3)))",
    "euclidean_clusters_over_1e30_m": (
        "P.euclidean_clusters(np.random.default_rng(0).uniform(-1e30, 1e30, (200, 3)), min_size=1)"
    ),
    "organized_clusters_1x1": (
        "P.euclidean_clusters(np.zeros((1, 1, 3)), method='organized', min_size=1)"
    ),
    "ransac_on_identical_points": "P.remove_planes(np.zeros((100, 3)), min_inliers=3)",
    "supervoxels_on_identical_points": "P.supervoxel_clusters(np.zeros((500, 3)), min_size=1)",
}


@pytest.mark.parametrize("name", list(CRASH_CANDIDATES))
def test_extreme_inputs_do_not_crash_the_interpreter(name):
    code = f"""
        import numpy as np
        from affordpcl import perception as P
        try:
            {CRASH_CANDIDATES[name]}
        except (ValueError, TypeError) as error:
            print("raised", type(error).__name__, error)
        else:
            print("returned")
        print("survived")
    """
    result = _run_child(code)
    cause = (
        "SIGSEGV" if result.returncode == -11 else "SIGABRT" if result.returncode == -6 else "error"
    )
    assert result.returncode == 0, (
        f"{name}: the interpreter died with code {result.returncode} ({cause}); "
        f"stderr: {result.stderr.strip()[-300:]}"
    )
    assert result.stdout.rstrip().endswith("survived")


# --- small files that once crashed, hung or exhausted the machine: each one given to `affordpcl
# segment` in a child with a memory cap and a timeout, which must answer exit 2 and one line ---

MEMORY_CAP = 3 << 30  # address space: the interpreter with PCL, numpy and joblib takes ~1.5 GB
PCD_HEADER = (
    "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
    "WIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA {data}\n"
)


def _lzf_literals(data: bytes) -> bytes:
    """Valid LZF of `data` made of literal runs only (a control byte < 32, then that + 1 bytes)."""
    return b"".join(
        bytes([len(data[i : i + 32]) - 1]) + data[i : i + 32] for i in range(0, len(data), 32)
    )


def _compressed_pcd(n_header: int, points: np.ndarray, uncompressed: int | None = None) -> bytes:
    """A binary_compressed PCD of `points` whose header declares n_header points, and whose
    size field declares `uncompressed` bytes (default: the true size)."""
    data = np.ascontiguousarray(points.astype("<f4").T).tobytes()  # field by field
    body = _lzf_literals(data)
    sizes = struct.pack("<II", len(body), len(data) if uncompressed is None else uncompressed)
    return PCD_HEADER.format(n=n_header, data="binary_compressed").encode() + sizes + body


def _probe_files(directory: str) -> dict:
    """name -> path of each small hostile input."""
    ten = np.random.default_rng(4).uniform(0, 1, (10, 3))
    files = {
        "compressed_sizes_zero": _write(
            directory,
            "zero_sizes.pcd",
            PCD_HEADER.format(n=10, data="binary_compressed").encode()
            + struct.pack("<II", 0, 0)
            + bytes(64),
        ),
        "compressed_width_1000000_data_for_10": _write(
            directory, "width_1e6.pcd", _compressed_pcd(1_000_000, ten)
        ),
        "compressed_claims_its_lzf_unpacks_to_the_width": _write(
            directory, "claims_width.pcd", _compressed_pcd(1_000_000, ten, 12_000_000)
        ),
        "compressed_uncompressed_size_0xfffffff0": _write(
            directory, "huge_size.pcd", _compressed_pcd(10, ten, 0xFFFFFFF0)
        ),
        "ascii_width_1e9": _write(
            directory, "ascii_1e9.pcd", PCD_HEADER.format(n=10**9, data="ascii") + "1 2 3\n" * 10
        ),
        "binary_width_1e9": _write(
            directory,
            "binary_1e9.pcd",
            PCD_HEADER.format(n=10**9, data="binary").encode() + ten.astype("<f4").tobytes(),
        ),
        "compressed_width_1e9": _write(directory, "comp_1e9.pcd", _compressed_pcd(10**9, ten)),
        "ply_with_a_list_in_its_vertices": _write(
            directory,
            "list.ply",
            "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
            "property float z\nproperty list uchar int ids\nend_header\n"
            "0 0 1 2 5 6\n1 0 1 1 7\n",
        ),
    }
    os.symlink("/dev/zero", os.path.join(directory, "zero.pcd"))
    files["symlink_to_dev_zero"] = os.path.join(directory, "zero.pcd")
    os.mkfifo(os.path.join(directory, "pipe.pcd"))
    files["named_pipe"] = os.path.join(directory, "pipe.pcd")
    np.savez(os.path.join(directory, "cloud.npz"), points=ten)
    whole = open(os.path.join(directory, "cloud.npz"), "rb").read()
    files["truncated_npz"] = _write(directory, "truncated.npz", whole[: len(whole) // 2])
    files["garbled_npz"] = _write(directory, "garbled.npz", whole[:60] + bytes(200) + whole[260:])
    np.savez_compressed(os.path.join(directory, "deflated.npz"), points=np.zeros((1000, 3)))
    deflated = bytearray(open(os.path.join(directory, "deflated.npz"), "rb").read())
    deflated[80:90] = b"\xff" * 10  # inside the deflate stream, after the local header
    files["corrupt_deflate_npz"] = _write(directory, "corrupt_deflate.npz", bytes(deflated))
    np.savez_compressed(os.path.join(directory, "bomb.npz"), points=np.zeros((3_000_000, 3)))
    files["zip_bomb_npz"] = os.path.join(directory, "bomb.npz")
    header = np.lib.format.header_data_from_array_1_0(ten)
    lying = dict(header, shape=(10**9, 3))
    with open(os.path.join(directory, "lying.npy"), "wb") as stream:
        np.lib.format.write_array_header_1_0(stream, lying)
        stream.write(ten.tobytes())
    files["npy_lying_shape"] = os.path.join(directory, "lying.npy")
    with zipfile.ZipFile(os.path.join(directory, "lying.npz"), "w") as archive:
        archive.writestr("points.npy", open(files["npy_lying_shape"], "rb").read())
    files["npz_lying_shape"] = os.path.join(directory, "lying.npz")
    files["random_bytes_npy"] = _write(directory, "random.npy", np.random.default_rng(5).bytes(300))
    return files


@pytest.fixture(scope="module")
def probe_files(tmp_path_factory):
    return _probe_files(str(tmp_path_factory.mktemp("probes")))


with tempfile.TemporaryDirectory() as _directory:
    PROBE_NAMES = sorted(_probe_files(_directory))


def _cli_child(*args, timeout: float = 60.0):
    """`affordpcl ARGS` in a fresh interpreter under MEMORY_CAP."""
    import resource

    import affordpcl

    def cap():
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_CAP, MEMORY_CAP))

    package_root = os.path.dirname(os.path.dirname(os.path.abspath(affordpcl.__file__)))
    env = dict(os.environ, PYTHONPATH=package_root)
    return subprocess.run(
        [sys.executable, "-m", "affordpcl.cli", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
        preexec_fn=cap,
    )


def _assert_refused(result, path):
    # pybullet's C code prints its build time to stderr when a verb imports it (train does,
    # through the corpus views): not affordpcl's line, and out of its hands until then.
    lines = [
        line for line in result.stderr.strip().splitlines() if "pybullet build time" not in line
    ]
    assert result.returncode == 2, f"exit {result.returncode}; stderr: {result.stderr[-500:]}"
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr[-500:]
    assert os.path.basename(path) in lines[0], lines[0]


@pytest.mark.parametrize("name", PROBE_NAMES)
def test_hostile_files_are_refused_in_one_line(probe_files, name):
    result = _cli_child("segment", probe_files[name])
    _assert_refused(result, probe_files[name])
    if name == "ply_with_a_list_in_its_vertices":
        assert "list property 'ids'" in result.stderr


@pytest.mark.parametrize(
    "name", [n for n in PROBE_NAMES if n not in ("named_pipe", "symlink_to_dev_zero")]
)  # those two would hang or fill this process should they regress: the child test has them
def test_hostile_files_raise_value_error_in_process(probe_files, name):
    with pytest.raises(ValueError, match=re.escape(os.path.basename(probe_files[name]))):
        load_cloud(probe_files[name])


def test_labels_json_nested_100000_deep_is_refused(tmp_path):
    (tmp_path / "labels.json").write_text("[" * 100_000 + "]" * 100_000)
    model = str(tmp_path / "model.npz")
    result = _cli_child("train", "--corpus", str(tmp_path), "--out", model, timeout=120)
    _assert_refused(result, "labels.json")
    assert "deep" in result.stderr


def test_a_path_that_is_not_utf8_loads(tmp_path):
    cloud = Cloud(np.random.default_rng(6).uniform(0, 1, (20, 3)))
    for suffix in (b".pcd", b".ply", b".npz"):
        path = os.fsencode(tmp_path) + b"/\xff\xfe" + suffix
        save_cloud(path, cloud)
        np.testing.assert_allclose(load_cloud(path).points, cloud.points, rtol=1e-6)
    empty = os.fsencode(tmp_path) + b"/\xff.pcd"
    open(empty, "wb").close()
    with pytest.raises(ValueError, match=re.escape(os.fsdecode(empty))):
        load_cloud(empty)


def test_jobs_are_capped_at_the_cores_available():
    from affordpcl.cli import build_parser
    from affordpcl.cli._learning import jobs

    cores = len(os.sched_getaffinity(0))
    assert jobs("1000") == cores and jobs("-1") == cores and jobs("1") == 1
    for bad in ("0", "-2", "two"):
        with pytest.raises(argparse.ArgumentTypeError):
            jobs(bad)
    assert build_parser().parse_args(["predict", "builtin", "x.pcd", "-j", "1000"]).jobs == cores


@pytest.mark.parametrize(
    "args, message",
    [
        ([], "give a cloud file or --depth"),
        (["cloud.pcd", "--depth", "d.png", "--intrinsics", "1,1,0,0"], "not both"),
        (["cloud.pcd", "--rgb", "c.png"], "--rgb goes with --depth"),
        (["--depth", "d.png"], "needs --intrinsics"),
        (["--depth", "d.png", "--intrinsics", "525,525,320"], "four numbers"),
        (["--depth", "d.png", "--intrinsics", "a,b,c,d"], "four numbers"),
    ],
)
@pytest.mark.parametrize("verb", [["segment"], ["predict", "builtin"]])
def test_input_options_that_do_not_go_together(verb, args, message, capsys):
    from affordpcl.cli import main

    assert main([*verb, *args]) == 2
    error = capsys.readouterr().err.strip().splitlines()
    assert len(error) == 1 and message in error[0], error
