"""Property-based fuzzing of the C++ bindings through the perception API (hypothesis).

Each public function gets random clouds (tiny to small, flat / organized /
wrongly shaped, several dtypes and memory layouts, with NaN, inf, huge and
denormal values injected) and random parameters drawn both inside and outside
their valid ranges. The call must either return a well-formed result or raise
ValueError / TypeError: any other exception fails, and a crash would take the
test process down.

The inputs that once crashed the interpreter (tiny organized images, clouds
spanning more voxels than PCL's octree can key, texlets far enough apart to
overflow float32) are in the fuzzed ranges; test_bad_input.py also runs them
in a child interpreter.

Settings: derandomize=True (the same examples every run), deadline=None,
database=None (nothing written to the repository), max_examples modest so the
file runs in well under a minute.
"""

from __future__ import annotations

import math
import os
import re
import resource
import subprocess
import sys
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

import shapes
from affordpcl import Cloud, perception

FUZZ = settings(
    max_examples=150,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[
        HealthCheck.too_slow,
        HealthCheck.filter_too_much,
        HealthCheck.data_too_large,
    ],
)

SPECIAL = [math.nan, math.inf, -math.inf, 1e38, -1e38, 3.4e38, 1e30, 1e-40, -0.0, 0.0, 1e-8]


# --- strategies ----------------------------------------------------------------------------------


@st.composite
def clouds(draw, allow_bad_shapes=True):
    """Random point arrays; mostly (N, 3) or (H, W, 3), sometimes another shape."""
    kinds = ["flat"] * 5 + ["organized"] * 2 + (["bad"] if allow_bad_shapes else [])
    kind = draw(st.sampled_from(kinds))
    if kind == "flat":
        shape = (draw(_mostly(st.integers(1, 300), st.integers(0, 3))), 3)
    elif kind == "organized":
        side = _mostly(st.integers(1, 24), st.integers(0, 2))
        shape = (draw(side), draw(side), 3)
    else:
        shape = draw(st.sampled_from([(6, 2), (6, 4), (6, 3, 1), (9,), (0,), (2, 2, 2, 3), (3, 3)]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    scale = draw(st.sampled_from([1e-4, 0.01, 0.1, 0.5, 10.0, 1e4]))
    structure = draw(st.sampled_from(["uniform", "plane", "blobs", "identical", "line"]))
    n = int(np.prod(shape[:-1])) if len(shape) > 1 else 0
    if structure == "plane" and len(shape) > 1 and shape[-1] == 3:
        flat = np.c_[rng.uniform(-scale, scale, (n, 2)), np.zeros(n)]
    elif structure == "blobs" and len(shape) > 1 and shape[-1] == 3:
        centres = rng.uniform(-scale, scale, (3, 3))
        flat = centres[rng.integers(0, 3, n)] + rng.normal(0, scale / 20, (n, 3))
    elif structure == "identical" and len(shape) > 1 and shape[-1] == 3:
        flat = np.tile(rng.uniform(-scale, scale, 3), (n, 1))
    elif structure == "line" and len(shape) > 1 and shape[-1] == 3:
        flat = np.outer(rng.uniform(-scale, scale, n), rng.normal(size=3))
    else:
        flat = rng.uniform(-scale, scale, int(np.prod(shape)))
    points = np.asarray(flat, dtype=np.float64).reshape(shape)
    if points.ndim >= 2 and points.shape[-1] == 3:
        points[..., 2] += 1.0  # in front of the sensor
    if draw(st.integers(0, 3)) == 0:  # a quarter of the clouds get special values
        for value in draw(st.lists(st.sampled_from(SPECIAL), min_size=1, max_size=3)):
            if points.size:
                points.flat[rng.integers(points.size)] = value
    if draw(st.booleans()) and points.ndim >= 2 and points.size:  # whole missing rows (NaN points)
        points.reshape(-1, points.shape[-1])[rng.random(points.size // points.shape[-1]) < 0.2] = (
            np.nan
        )
    dtype = draw(st.sampled_from([np.float32, np.float32, np.float64, np.float16, np.int32]))
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        points = points.astype(dtype)
    layout = draw(st.sampled_from(["c", "c", "fortran", "strided"]))
    if layout == "fortran":
        points = np.asfortranarray(points)
    elif layout == "strided" and points.ndim >= 1:
        big = np.zeros((2 * points.shape[0],) + points.shape[1:], points.dtype)
        big[::2] = points
        points = big[::2]
    return points


@st.composite
def object_clouds(draw):
    """A posed analytic shape (tests/shapes.py), possibly standing on a table plane, with
    specials."""
    name = draw(st.sampled_from(shapes.ALL_SHAPES))
    seed = draw(st.integers(0, 2**16))
    rng = np.random.default_rng(seed)
    view = shapes.sample_shape(
        name,
        seed=seed,
        density=draw(st.sampled_from([5e4, 2e5, 4e5])),
        rotation=shapes.random_rotation(rng),
        translation=(0.0, 0.0, 1.0),
        noise=draw(st.sampled_from([0.0, 0.0, 0.001, 0.005])),
    )
    points = view.points.astype(np.float64)
    if draw(st.booleans()):
        table = np.c_[rng.uniform(-0.4, 0.4, (2000, 2)), np.full(2000, -0.12)] + (0.0, 0.0, 1.0)
        points = np.concatenate([table, points])
    if draw(st.integers(0, 3)) == 0:
        for value in draw(st.lists(st.sampled_from(SPECIAL), min_size=1, max_size=3)):
            points.flat[rng.integers(points.size)] = value
    return points.astype(draw(st.sampled_from([np.float32, np.float64])))


def any_clouds():
    return st.one_of(clouds(), object_clouds())


weird_numbers = st.sampled_from(
    [
        0,
        -1,
        0.0,
        -0.5,
        math.nan,
        math.inf,
        -math.inf,
        1e-12,
        1e12,
        1e39,
        2**31,
        2**63,
        True,
        False,
        None,
        "1",
        b"x",
        [1],
        1 + 2j,
    ]
)


def _mostly(valid, invalid, one_in=8):
    """`valid`, except one draw in `one_in` from `invalid`."""
    return st.integers(0, one_in - 1).flatmap(lambda k: invalid if k == 0 else valid)


def positive_real(low, high):
    return _mostly(st.floats(low, high), weird_numbers)


def fraction():
    return _mostly(st.floats(0.0, 1.0), weird_numbers)


def count(low, high):
    return _mostly(st.integers(low, high), st.one_of(weird_numbers, st.integers(-(2**40), 2**40)))


def viewpoint():
    return _mostly(
        st.tuples(st.floats(-2, 2), st.floats(-2, 2), st.floats(-2, 2)),
        st.one_of(
            st.tuples(*[st.sampled_from([0.0, math.nan, math.inf, 1e39, -1.0])] * 3),
            st.lists(st.floats(-1, 1), max_size=4),
            st.none(),
            st.just("abc"),
        ),
    )


@st.composite
def colours_for(draw, points):
    kind = draw(
        st.sampled_from(["none"] * 4 + ["good"] * 4 + ["int64", "float", "shape", "range", "bool"])
    )
    shape = getattr(points, "shape", (0,))
    rng = np.random.default_rng(draw(st.integers(0, 1000)))
    if kind == "none":
        return None
    if kind == "good":
        return rng.integers(0, 256, shape, dtype=np.uint8)
    if kind == "int64":
        return rng.integers(0, 256, shape).astype(np.int64)
    if kind == "float":
        return rng.uniform(0, 255, shape)
    if kind == "shape":
        return rng.integers(0, 256, (3, 3), dtype=np.uint8)
    if kind == "range":
        return rng.integers(-5, 300, shape)
    return np.zeros(shape, bool)


@st.composite
def indices_for(draw, points):
    n = int(np.prod(points.shape[:-1])) if points.ndim >= 2 else 0
    kind = draw(st.sampled_from(["none"] * 4 + ["valid"] * 4 + ["out", "float", "2d", "empty"]))
    rng = np.random.default_rng(draw(st.integers(0, 1000)))
    if kind == "none":
        return None
    if kind == "valid":
        return (
            np.sort(rng.choice(n, size=rng.integers(0, n + 1), replace=False))
            if n
            else np.array([], np.int64)
        )
    if kind == "out":
        return np.array([0, n, -1])
    if kind == "float":
        return np.arange(min(n, 5), dtype=np.float64)
    if kind == "2d":
        return np.zeros((2, 2), np.int64)
    return np.array([], np.int64)


def _optional(draw, strategies: dict) -> dict:
    """A random subset of the keyword arguments, each from its strategy."""
    return {name: draw(s) for name, s in strategies.items() if draw(st.booleans())}


# --- checks of well-formed results ---------------------------------------------------------------


def _n_points(points):
    array = np.asarray(points)
    return int(np.prod(array.shape[:-1]))


def _finite_mask(points):
    flat = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    return np.isfinite(flat).all(axis=1)


def _check_index_array(indices, n, finite=None):
    assert isinstance(indices, np.ndarray) and indices.dtype == np.int64 and indices.ndim == 1
    if indices.size:
        assert indices.min() >= 0 and indices.max() < n
        assert np.all(np.diff(indices) > 0), "ascending and unique"
        if finite is not None:
            assert finite[indices].all(), "an index of a non-finite point"


def _check_clusters(clusters, points, kwargs):
    n, finite = _n_points(points), _finite_mask(points)
    assert isinstance(clusters, list)
    seen = np.zeros(n, bool)
    sizes = [len(c) for c in clusters]
    assert sizes == sorted(sizes, reverse=True)
    for c in clusters:
        _check_index_array(c, n, finite)
        assert not seen[c].any(), "clusters overlap"
        seen[c] = True


def _check_texlets(t):
    k = len(t)
    assert t.positions.shape == (k, 3) and t.normals.shape == (k, 3)
    assert t.planarity.shape == (k,) and t.counts.shape == (k,)
    assert np.isfinite(t.positions).all() and np.isfinite(t.planarity).all()
    if k:
        np.testing.assert_allclose(np.linalg.norm(t.normals, axis=1), 1.0, atol=1e-4)
        assert np.all((t.planarity >= 0) & (t.planarity <= 1 + 1e-6))
    assert t.colors is None or t.colors.shape == (k, 3)


def _check_histogram(h, bins, blocks=1):
    assert h.shape == (blocks * bins * bins,) and h.dtype == np.float32
    assert np.isfinite(h).all() and np.all(h >= 0)
    assert abs(float(h.sum()) - 1.0) < 1e-3


def _check_properties(p, n_expected=None):
    assert p.n_points >= 3
    if n_expected is not None:
        assert p.n_points == n_expected
    assert p.centroid.shape == (3,) and p.extent.shape == (3,) and p.axes.shape == (3, 3)
    assert 0.0 <= p.eccentricity <= 1.0 or math.isnan(p.eccentricity)
    assert p.area >= 0 or math.isnan(p.area)
    assert math.isnan(p.hue) or 0.0 <= p.hue < 360.0
    p.to_dict()


def _call(function, *args, **kwargs):
    """Run one fuzzed call: a result, or None after an accepted ValueError / TypeError."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            result = function(*args, **kwargs)
    except (ValueError, TypeError) as error:
        assert str(error), "an error without a message"
        event(f"raised {type(error).__name__}")
        return None
    event("returned a result")
    return result


# --- the fuzz tests ------------------------------------------------------------------------------


@FUZZ
@given(data=st.data())
def test_fuzz_remove_planes(data):
    points = data.draw(any_clouds())
    kwargs = _optional(
        data.draw,
        {
            "method": st.sampled_from(
                ["ransac", "ransac", "ransac", "organized", "organized", "bogus"]
            ),
            "max_planes": count(0, 4),
            "distance_threshold": positive_real(1e-4, 0.5),
            "threshold_range": positive_real(0.0, 3.0),
            "min_inliers": count(3, 200),
            "max_iterations": count(1, 300),
            "sample_size": count(3, 500),
            "seed": count(0, 2**32 - 1),
            "angular_threshold": positive_real(0.01, 1.0),
        },
    )
    if data.draw(st.booleans()):
        kwargs["indices"] = data.draw(indices_for(np.asarray(points)))
    result = _call(perception.remove_planes, points, **kwargs)
    if result is None:
        return
    n, finite = _n_points(points), _finite_mask(points)
    _check_index_array(result.remaining, n)
    for plane in result.planes:
        assert plane.coefficients.shape == (4,) and np.isfinite(plane.coefficients).all()
        assert abs(np.linalg.norm(plane.normal) - 1.0) < 1e-3 and plane.coefficients[3] >= 0
        _check_index_array(plane.inliers, n, finite)
        assert np.intersect1d(plane.inliers, result.remaining).size == 0


@FUZZ
@given(data=st.data())
def test_fuzz_euclidean_clusters(data):
    points = data.draw(any_clouds())
    kwargs = _optional(
        data.draw,
        {
            "tolerance": positive_real(1e-4, 1.0),
            "min_size": count(1, 50),
            "max_size": count(1, 500),
            "method": st.sampled_from(
                ["kdtree", "kdtree", "kdtree", "organized", "organized", "nope"]
            ),
        },
    )
    indices = data.draw(indices_for(np.asarray(points)))
    result = _call(perception.euclidean_clusters, points, indices, **kwargs)
    if result is not None:
        _check_clusters(result, points, kwargs)


@FUZZ
@given(data=st.data())
def test_fuzz_supervoxel_clusters(data):
    points = data.draw(any_clouds())
    kwargs = _optional(
        data.draw,
        {
            "voxel_resolution": positive_real(0.001, 0.05),
            "seed_resolution": positive_real(0.002, 0.2),
            "color_importance": positive_real(0.0, 2.0),
            "spatial_importance": positive_real(0.0, 2.0),
            "normal_importance": positive_real(0.0, 2.0),
            "concavity_tolerance": positive_real(0.0, 1.0),
            "smoothness_threshold": positive_real(1e-3, 1.0),
            "min_size": count(1, 50),
            "max_size": count(1, 500),
        },
    )
    colors = data.draw(colours_for(np.asarray(points)))
    indices = data.draw(indices_for(np.asarray(points)))
    result = _call(perception.supervoxel_clusters, points, colors, indices, **kwargs)
    if result is not None:
        _check_clusters(result, points, kwargs)


TEXLET_PARAMETERS = {
    "cell_size": positive_real(0.002, 0.1),
    "min_points": count(3, 20),
    "min_planarity": fraction(),
    "viewpoint": viewpoint(),
}


@FUZZ
@given(data=st.data())
def test_fuzz_texlets(data):
    points = data.draw(any_clouds())
    kwargs = _optional(data.draw, TEXLET_PARAMETERS)
    colors = data.draw(colours_for(np.asarray(points)))
    indices = data.draw(indices_for(np.asarray(points)))
    result = _call(perception.texlets, points, colors, indices, **kwargs)
    if result is not None:
        _check_texlets(result)


@FUZZ
@given(data=st.data())
def test_fuzz_describe(data):
    points = data.draw(any_clouds())
    kwargs = _optional(data.draw, {**TEXLET_PARAMETERS, "bins": count(1, 40)})
    colors = data.draw(colours_for(np.asarray(points)))
    result = _call(perception.describe, points, colors, **kwargs)
    if result is not None:
        _check_histogram(result, kwargs.get("bins", 12))


@FUZZ
@given(data=st.data())
def test_fuzz_relation_histogram(data):
    k = data.draw(st.integers(0, 40))
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    positions = rng.normal(size=(k, 3)) * data.draw(st.sampled_from([1e-6, 1.0, 1e6]))
    normals = rng.normal(size=(k, 3))
    for array in (positions, normals):
        for value in data.draw(st.lists(st.sampled_from(SPECIAL), max_size=2)):
            if array.size:
                array.flat[rng.integers(array.size)] = value
    shape_error = data.draw(st.sampled_from([None, None, None, "positions", "normals"]))
    if shape_error == "positions":
        positions = positions[:, :2]
    elif shape_error == "normals":
        normals = normals[:-1] if len(normals) else normals.reshape(0, 3)[:, :2]
    dtype = data.draw(st.sampled_from([np.float32, np.float64, np.int64, np.float16]))
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        positions, normals = positions.astype(dtype), normals.astype(dtype)
    bins = data.draw(count(1, 64))
    convexity = data.draw(st.booleans())
    result = _call(
        perception.relation_histogram, positions, normals, bins=bins, convexity=convexity
    )
    if result is not None:
        _check_histogram(result, bins, 2 if convexity else 1)


@FUZZ
@given(data=st.data())
def test_fuzz_object_properties(data):
    points = data.draw(any_clouds())
    kwargs = _optional(data.draw, {"area_cell_size": positive_real(0.001, 0.1)})
    colors = data.draw(colours_for(np.asarray(points)))
    indices = data.draw(indices_for(np.asarray(points)))
    result = _call(perception.object_properties, points, colors, indices, **kwargs)
    if result is not None:
        _check_properties(result)


@FUZZ
@given(data=st.data())
def test_fuzz_segment_objects(data):
    points = data.draw(any_clouds())
    kwargs = _optional(
        data.draw,
        {
            "voxel_size": positive_real(0.0, 0.05),
            "plane_method": st.sampled_from(["ransac"] * 3 + ["organized", "none"] * 2 + ["bogus"]),
            "max_planes": count(0, 3),
            "plane_distance": positive_real(1e-3, 0.1),
            "min_plane_inliers": count(3, 100),
            "cluster_method": st.sampled_from(
                ["supervoxel", "euclidean", "organized"] * 2 + ["bogus"]
            ),
            "cluster_tolerance": positive_real(1e-3, 0.5),
            "min_cluster_size": count(1, 30),
            "max_cluster_size": count(100, 5000),
            "supervoxel": _mostly(
                st.one_of(st.none(), st.just({"seed_resolution": 0.05})),
                st.sampled_from(
                    [
                        {"bogus": 1},
                        {"voxel_resolution": -1.0},
                        {"min_size": True},
                        {"seed_resolution": math.nan},
                    ]
                ),
            ),
            "describe": st.booleans(),
            "texlet_cell_size": positive_real(0.002, 0.1),
            "texlet_min_points": count(3, 20),
            "texlet_min_planarity": fraction(),
            "viewpoint": viewpoint(),
            "bins": count(1, 24),
            "seed": count(0, 2**32 - 1),
        },
    )
    colors = data.draw(colours_for(np.asarray(points)))
    result = _call(perception.segment_objects, points, colors, **kwargs)
    if result is None:
        return
    n, finite = _n_points(points), _finite_mask(points)
    labels = result.labels(n)
    assert labels.shape == (n,)
    seen = np.zeros(n, bool)
    for obj in result.objects:
        _check_index_array(obj.indices, n, finite)
        assert not seen[obj.indices].any()
        seen[obj.indices] = True
        _check_properties(obj.properties, len(obj.indices))
        if obj.descriptor is not None and obj.n_texlets >= 2:
            _check_histogram(obj.descriptor, kwargs.get("bins", 12), blocks=2)  # convexity split
    assert all(isinstance(v, float) and v >= 0 for v in result.timings_ms.values())


@FUZZ
@given(data=st.data())
def test_fuzz_cloud(data):
    points = data.draw(clouds())
    colors = data.draw(colours_for(np.asarray(points)))
    cloud = _call(Cloud, points, colors)
    if cloud is not None:
        assert cloud.points.dtype == np.float32 and cloud.points.flags.c_contiguous
        assert cloud.colors is None or (
            cloud.colors.dtype == np.uint8 and cloud.colors.shape == cloud.points.shape
        )
        assert not np.isinf(cloud.points).any()


@pytest.mark.parametrize("binary", [True, False])
@FUZZ
@given(data=st.data())
def test_fuzz_save_load_round_trip(tmp_path_factory, binary, data):
    """Any cloud the Cloud type accepts survives PCD and npz round trips, NaN included."""
    points = data.draw(clouds(allow_bad_shapes=False))
    colors = data.draw(colours_for(np.asarray(points)))
    cloud = _call(Cloud, points, colors)
    if cloud is None:
        return
    # A (1, W, 3) "organized" cloud comes back as (W, 3):
    # test_io.py::test_single_row_organized_cloud.
    assume(not (cloud.organized and cloud.shape[0] == 1))
    directory = tmp_path_factory.mktemp("fuzz_io", numbered=True)
    for name in ("cloud.pcd", "cloud.npz"):
        path = directory / name
        from affordpcl import load_cloud, save_cloud

        save_cloud(path, cloud, binary=binary)
        loaded = load_cloud(path)
        assert loaded.points.shape == cloud.points.shape
        if binary or name.endswith("npz"):
            np.testing.assert_array_equal(loaded.points, cloud.points)
        else:
            np.testing.assert_allclose(loaded.points, cloud.points, rtol=1e-5, atol=1e-30)
        if cloud.colors is not None:
            np.testing.assert_array_equal(loaded.colors, cloud.colors)


# --- the bindings added for learning: ESF and the view renderer ---------------------------------


@FUZZ
@given(data=st.data())
def test_fuzz_esf_descriptor(data):
    points = data.draw(any_clouds())
    seed = data.draw(_mostly(st.integers(0, 2**32 - 1), weird_numbers))
    result = _call(perception.esf_descriptor, points, seed=seed)
    if result is not None:
        assert result.shape == (640,) and np.isfinite(result).all() and (result >= 0).all()


@st.composite
def meshes(draw):
    """Random triangle soups: sizes from a crumb to a table, special values, bad indices."""
    from affordpcl.corpus import Mesh

    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n = draw(_mostly(st.integers(3, 60), st.integers(0, 2)))
    scale = draw(
        _mostly(st.sampled_from([0.005, 0.03, 0.1, 0.3]), st.sampled_from([1e-4, 3.0, 100.0]))
    )
    vertices = rng.uniform(-scale, scale, (n, 3))
    if n and draw(st.integers(0, 5)) == 0:
        vertices[rng.integers(0, n)] = draw(st.sampled_from(SPECIAL))
    m = draw(_mostly(st.integers(1, 80), st.integers(0, 0)))
    faces = rng.integers(0, max(n, 1), (m, 3))
    corruption = draw(st.sampled_from(["none"] * 6 + ["negative", "beyond", "float", "shape"]))
    if corruption == "negative" and m:
        faces[0, 0] = -1
    elif corruption == "beyond" and m:
        faces[0, 1] = n
    elif corruption == "float":
        faces = faces.astype(np.float64) + 0.5
    elif corruption == "shape":
        faces = faces.reshape(-1)[: 2 * (faces.size // 2)].reshape(-1, 2)
    return Mesh(vertices, faces)


VIEW_PARAMETERS = {
    "n_views": count(1, 3),
    "distance": _mostly(
        st.sampled_from([(0.7, 1.3), (0.2, 0.4), (1.5, 3.0)]),
        st.sampled_from([(1.0, 0.5), (0.0, 1.0), (math.nan, 1.0)]),
    ),
    "noise": st.booleans(),
    "width": count(16, 160),
    "height": count(16, 120),
    "min_points": count(3, 100),
}


@settings(FUZZ, max_examples=400)  # a quarter of the draws get far enough to render
@given(data=st.data())
def test_fuzz_object_and_scene_views(data):
    from affordpcl.corpus.views import ViewParams, object_views, scene_views

    mesh = data.draw(meshes())
    try:
        params = ViewParams(**_optional(data.draw, VIEW_PARAMETERS))
    except (ValueError, TypeError):
        event("parameters refused")
        return
    render = data.draw(st.sampled_from([object_views, object_views, scene_views]))
    result = _call(render, mesh, params=params, seed=data.draw(st.integers(0, 2**31 - 1)))
    if result is not None:
        assert len(result) == params.n_views
        for cloud in result:
            assert cloud.ndim == 2 and cloud.shape[1] == 3 and np.isfinite(cloud).all()


# --- mutated files through the loaders, in a child with a memory cap ------------------------------

# A seeded, hence repeatable, set of mutations: 600 take ~15 s; AFFORDPCL_FILE_FUZZ=N tries more.
FILE_FUZZ_INPUTS = int(os.environ.get("AFFORDPCL_FILE_FUZZ", "600"))
FILE_FUZZ_MEMORY = 3 << 30


def _seed_files(directory) -> list:
    """Valid files of every format the loaders read, the mutations' starting points."""
    from affordpcl import save_cloud

    rng = np.random.default_rng(11)
    cloud = Cloud(
        rng.uniform(-1, 1, (4, 5, 3)).astype(np.float32), rng.integers(0, 256, (4, 5, 3), np.uint8)
    )
    paths = []
    for name, binary in [("a.pcd", False), ("b.pcd", True), ("a.ply", False), ("b.ply", True)]:
        save_cloud(directory / name, cloud, binary=binary)
        paths.append(directory / name)
    save_cloud(directory / "c.npz", cloud)
    np.savez_compressed(directory / "d.npz", points=cloud.points)
    np.save(directory / "e.npy", cloud.flat_points())
    # binary_compressed, as PCL writes it: sizes, then LZF of the fields one after the other.
    data = np.ascontiguousarray(cloud.flat_points().T).tobytes()
    lzf = b"".join(
        bytes([len(data[i : i + 32]) - 1]) + data[i : i + 32] for i in range(0, len(data), 32)
    )
    header = (
        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 20\nHEIGHT 1\n"
        "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 20\nDATA binary_compressed\n"
    )
    (directory / "f.pcd").write_bytes(
        header.encode() + np.array([len(lzf), len(data)], "<u4").tobytes() + lzf
    )
    return [
        *paths,
        directory / "c.npz",
        directory / "d.npz",
        directory / "e.npy",
        directory / "f.pcd",
    ]


def _mutate(data: bytes, rng) -> bytes:
    """One to three of: flipped bytes, a header number made huge, zero or negative, a cut, a
    repeated or deleted chunk."""
    data = bytearray(data)
    for _ in range(rng.integers(1, 4)):
        kind = rng.integers(0, 5)
        at = int(rng.integers(0, max(len(data), 1)))
        if kind == 0 and data:
            for k in rng.integers(0, len(data), rng.integers(1, 9)):
                data[k] = int(rng.integers(0, 256))
        elif kind == 1:
            numbers = list(re.finditer(rb"\d+", bytes(data[:300])))
            if numbers:
                m = numbers[rng.integers(0, len(numbers))]
                new = rng.choice([b"0", b"-1", b"4294967295", b"1000000000", b"65536", b"3"])
                data[m.start() : m.end()] = new
        elif kind == 2:
            del data[at:]
        elif kind == 3:
            end = at + int(rng.integers(1, 64))
            data[at:at] = data[at:end] * int(rng.integers(1, 4))
        else:
            del data[at : at + int(rng.integers(1, 64))]
    return bytes(data)


def test_fuzz_mutated_files_in_a_child(tmp_path):
    """Every mutated file loads or raises ValueError / OSError, in a child under a memory cap:
    no signal, no other exception, no hang."""
    import affordpcl

    seeds = _seed_files(tmp_path)
    rng = np.random.default_rng(12)
    inputs = []
    for k in range(FILE_FUZZ_INPUTS):
        seed = seeds[k % len(seeds)]
        path = tmp_path / f"m{k}{seed.suffix}"
        path.write_bytes(_mutate(seed.read_bytes(), rng))
        inputs.append(str(path))
    code = (
        "import sys\nfrom affordpcl import load_cloud\n"
        "counts = {'loaded': 0, 'refused': 0}\n"
        "for path in sys.argv[1:]:\n"
        "    print(path, flush=True)\n"
        "    try:\n        load_cloud(path)\n        counts['loaded'] += 1\n"
        "    except (ValueError, OSError):\n        counts['refused'] += 1\n"
        "print('done', counts)\n"
    )

    def cap():
        resource.setrlimit(resource.RLIMIT_AS, (FILE_FUZZ_MEMORY, FILE_FUZZ_MEMORY))

    package_root = os.path.dirname(os.path.dirname(os.path.abspath(affordpcl.__file__)))
    result = subprocess.run(
        [sys.executable, "-c", code, *inputs],
        capture_output=True,
        text=True,
        timeout=300,
        preexec_fn=cap,
        env=dict(os.environ, PYTHONPATH=package_root),
    )
    last = result.stdout.strip().splitlines()[-1:]
    assert result.returncode == 0, (
        f"the child died ({result.returncode}) at {last}: {result.stderr[-800:]}"
    )
    assert last[0].startswith("done"), last
    print(last[0])  # how many loaded and how many were refused (pytest -s shows it)
