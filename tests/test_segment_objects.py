"""segment_objects, the scene pipeline, on analytic scenes; Segmentation.labels() and timings.

End-to-end scores leave out the points within 3 cm of a true plane: at the
pipeline's plane threshold (1 cm, growing with range for RANSAC) the bottom
centimetres of an object are indistinguishable from the table it stands on,
so whether they go to the table or the object is not a segmentation error.
Each ARI is paired with a precision check (segmented points are object points)
because segmentation_ari does not penalise a segment made of background
points (test_segmentation_ari_penalises_a_background_segment).
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from affordpcl import Cloud, perception
from affordpcl.evaluate.segmentation import match_objects, segmentation_ari
from affordpcl.plausibility import SEGMENTATION_RULE, ObjectRule
from conftest import memo_by_identity

PLANE_METHODS = ("ransac", "organized")
CLUSTER_METHODS = ("supervoxel", "euclidean", "organized")
STAGES = ["finite", "planes", "clusters", "bottoms", "properties", "descriptors"]


@memo_by_identity
def _segment(s, plane_method, cluster_method, voxel_size=0.0):
    return perception.segment_objects(
        s.points,
        s.colors,
        plane_method=plane_method,
        cluster_method=cluster_method,
        voxel_size=voxel_size,
    )


def _scores(t, seg):
    predicted = seg.labels(t.n)
    reference = np.where(t.near_plane, -1, t.objects)
    ari = segmentation_ari(reference, np.where(t.near_plane, -1, predicted))
    in_objects = predicted >= 0
    precision = (t.object_mask | t.near_plane)[in_objects].mean() if in_objects.any() else 0.0
    matches = match_objects(reference, np.where(t.near_plane, -1, predicted))
    return ari, precision, matches


CASES = [
    (name, noise, pm, cm)
    for name in ("tabletop", "wall")
    for noise in (False, True)
    for pm in PLANE_METHODS
    for cm in CLUSTER_METHODS
]
CASES += [("touching", noise, pm, "supervoxel") for noise in (False, True) for pm in PLANE_METHODS]


@pytest.mark.parametrize("name, noise, plane_method, cluster_method", CASES)
def test_objects_found_on_synthetic_scenes(scene, truth, name, noise, plane_method, cluster_method):
    s = scene(name, noise=noise)
    t = truth(s)
    seg = _segment(s, plane_method, cluster_method)
    ari, precision, matches = _scores(t, seg)
    what = (
        f"{name!r} noise={noise} planes={plane_method} clusters={cluster_method}: "
        f"{len(seg.objects)} objects of sizes {[len(o.indices) for o in seg.objects]}"
    )
    assert len(seg.planes) == len(s.planes), what
    assert len(seg.objects) == len(s.object_labels), what
    assert ari >= (0.9 if noise else 0.95), f"{what}: ARI {ari:.4f}"
    assert precision >= 0.98, f"{what}: precision {precision:.4f}"
    assert min(m.iou for m in matches) >= 0.85, [
        (s.label_names[m.truth_id], round(m.iou, 3)) for m in matches
    ]


@pytest.mark.parametrize("cluster_method", ("supervoxel", "euclidean"))
def test_voxel_grid_maps_back_to_input_points(scene, truth, cluster_method):
    s = scene("tabletop", noise=True)
    t = truth(s)
    seg = _segment(s, "ransac", cluster_method, 0.005)
    assert list(seg.timings_ms) == ["finite", "voxel_grid"] + STAGES[1:]
    assert len(seg.objects) == len(s.object_labels)
    ari, precision, _ = _scores(t, seg)
    assert ari >= 0.9 and precision >= 0.98
    for obj in seg.objects:
        assert t.finite[obj.indices].all()
        np.testing.assert_array_equal(obj.points, s.points.reshape(-1, 3)[obj.indices])
    # Full-resolution points are returned, not voxel centroids: about as many as without a grid.
    full = _segment(s, "ransac", cluster_method)
    assert sum(len(o.indices) for o in seg.objects) == pytest.approx(
        sum(len(o.indices) for o in full.objects), rel=0.1
    )


def test_object_hues_match_the_scene_colours(scene, truth):
    """tabletop: red box, blue sphere, green cylinder, yellow box (RGB in sim/synthetic.py)."""
    s = scene("tabletop")
    t = truth(s)
    seg = _segment(s, "ransac", "supervoxel")
    expected = {"box": 0.0, "sphere": 222.0, "cylinder": 129.0, "box_2": 51.0}
    labels = seg.labels(t.n)
    for k, obj in enumerate(seg.objects):
        truth_label = np.bincount(t.labels[obj.indices][t.object_mask[obj.indices]]).argmax()
        name = s.label_names[int(truth_label)]
        hue = obj.properties.hue
        assert not obj.properties.achromatic
        gap = abs((hue - expected[name] + 180) % 360 - 180)
        assert gap <= 10, f"{name}: hue {hue} vs {expected[name]}"
        assert (labels[obj.indices] == k).all()


def test_segmented_object_fields(scene):
    s = scene("tabletop", noise=True)
    seg = _segment(s, "ransac", "supervoxel")
    flat_points, flat_colors = s.points.reshape(-1, 3), s.colors.reshape(-1, 3)
    sizes = [len(o.indices) for o in seg.objects]
    assert sizes == sorted(sizes, reverse=True), "largest first"
    for obj in seg.objects:
        assert obj.indices.dtype == np.int64 and np.all(np.diff(obj.indices) > 0)
        np.testing.assert_array_equal(obj.points, flat_points[obj.indices])
        np.testing.assert_array_equal(obj.colors, flat_colors[obj.indices])
        assert obj.properties.n_points == len(obj.indices)
        np.testing.assert_allclose(obj.centroid, obj.points.mean(axis=0), atol=1e-4)
        np.testing.assert_array_equal(obj.extent, obj.properties.extent)
        assert obj.descriptor.shape == (288,) and obj.descriptor.dtype == np.float32
        assert obj.n_texlets >= 2
        assert np.all(obj.descriptor >= 0)
        assert obj.descriptor.sum() == pytest.approx(1.0, abs=1e-4)
    everything = np.concatenate([o.indices for o in seg.objects])
    assert np.unique(everything).size == everything.size, "objects overlap"


def test_descriptor_matches_describe_on_the_object(scene):
    """The pipeline's descriptor is describe() of the object's own points (convexity split by
    default; the plain histogram with convexity=False)."""
    s = scene("wall")
    seg = _segment(s, "ransac", "supervoxel")
    plain = perception.segment_objects(s.points, s.colors, convexity=False)
    assert len(plain.objects) == len(seg.objects)
    for obj, flat in zip(seg.objects, plain.objects):
        alone = perception.describe(obj.points, obj.colors, convexity=True)
        np.testing.assert_allclose(obj.descriptor, alone, atol=1e-6)
        np.testing.assert_array_equal(flat.indices, obj.indices)
        np.testing.assert_allclose(
            flat.descriptor, perception.describe(obj.points, obj.colors), atol=1e-6
        )


def test_bins_and_describe_flag(scene):
    s = scene("tabletop")
    seg = perception.segment_objects(s.points, s.colors, bins=8)
    assert all(o.descriptor.shape == (2 * 64,) for o in seg.objects)
    plain = perception.segment_objects(s.points, s.colors, bins=8, convexity=False)
    assert all(o.descriptor.shape == (64,) for o in plain.objects)
    bare = perception.segment_objects(s.points, s.colors, describe=False)
    assert "descriptors" not in bare.timings_ms
    assert len(bare.objects) == len(seg.objects)
    for obj in bare.objects:
        assert (
            obj.descriptor is None or (obj.descriptor.size == 0) or np.isnan(obj.descriptor).all()
        )
        assert obj.n_texlets == 0


def test_no_plane_removal(scene):
    s = scene("tabletop")
    seg = perception.segment_objects(
        s.points, s.colors, plane_method="none", cluster_method="organized", describe=False
    )
    assert seg.planes == []
    assert seg.objects, "the table (with everything on it) is still an object"
    assert (seg.labels(s.labels.size) != -2).all()


def test_labels(scene, truth):
    s = scene("tabletop", noise=True)
    t = truth(s)
    seg = _segment(s, "ransac", "supervoxel")
    labels = seg.labels(t.n)
    assert labels.shape == (t.n,) and labels.dtype == np.int64
    for k, obj in enumerate(seg.objects):
        assert (labels[obj.indices] == k).all()
    in_objects = np.concatenate([o.indices for o in seg.objects])
    in_planes = np.setdiff1d(np.concatenate([p.inliers for p in seg.planes]), in_objects)
    assert (labels[in_planes] == -2).all()
    rest = np.setdiff1d(np.arange(t.n), np.union1d(in_objects, in_planes))
    assert (labels[rest] == -1).all()
    assert (labels[~t.finite] == -1).all(), "missing depth is in no object and no plane"
    # Planes hold (almost only) plane points.
    assert t.plane_mask[labels == -2].mean() >= 0.95


def test_timings(scene):
    s = scene("wall")
    start = time.perf_counter()
    seg = perception.segment_objects(s.points, s.colors)
    elapsed_ms = 1000 * (time.perf_counter() - start)
    assert list(seg.timings_ms) == STAGES, "stages in pipeline order"
    assert all(isinstance(v, float) and v >= 0 for v in seg.timings_ms.values())
    assert sum(seg.timings_ms.values()) <= elapsed_ms + 1.0


def test_cloud_input_equals_arrays(scene):
    s = scene("wall")
    a = _segment(s, "ransac", "supervoxel")
    b = perception.segment_objects(Cloud(s.points, s.colors))
    assert len(a.objects) == len(b.objects)
    for x, y in zip(a.objects, b.objects):
        np.testing.assert_array_equal(x.indices, y.indices)
        np.testing.assert_array_equal(x.descriptor, y.descriptor)
    with pytest.raises(ValueError, match="colou?rs"):
        perception.segment_objects(Cloud(s.points, s.colors), s.colors)


def test_flat_input_gives_the_same_objects(scene):
    """RANSAC planes and supervoxels do not use the pixel grid: an (N, 3) copy segments the same."""
    s = scene("tabletop")
    a = _segment(s, "ransac", "supervoxel")
    b = perception.segment_objects(s.points.reshape(-1, 3), s.colors.reshape(-1, 3))
    assert [len(o.indices) for o in a.objects] == [len(o.indices) for o in b.objects]
    for x, y in zip(a.objects, b.objects):
        np.testing.assert_array_equal(x.indices, y.indices)


def test_deterministic(scene):
    s = scene("touching", noise=True)
    a = perception.segment_objects(s.points, s.colors)
    b = perception.segment_objects(s.points, s.colors)
    assert [o.indices.tolist() for o in a.objects] == [o.indices.tolist() for o in b.objects]
    assert [p.coefficients.tolist() for p in a.planes] == [
        p.coefficients.tolist() for p in b.planes
    ]


def test_cluster_size_bounds(scene):
    # The bounds apply to the clusters, before bottoms are reclaimed from the
    # table: compare clusters without that step.
    s = scene("tabletop")
    plain = dict(cluster_method="euclidean", bottom_cell_size=0.0, describe=False)
    sizes = [
        len(o.indices) for o in perception.segment_objects(s.points, s.colors, **plain).objects
    ]
    cut = (sizes[0] + sizes[1]) // 2
    seg = perception.segment_objects(s.points, s.colors, max_cluster_size=cut, **plain)
    assert [len(o.indices) for o in seg.objects] == sizes[1:]
    seg = perception.segment_objects(s.points, s.colors, min_cluster_size=cut, **plain)
    assert [len(o.indices) for o in seg.objects] == sizes[:1]


def test_supervoxel_overrides(scene):
    s = scene("tabletop")
    seg = perception.segment_objects(s.points, s.colors, supervoxel={"seed_resolution": 0.04})
    assert len(seg.objects) == len(s.object_labels)
    with pytest.raises(ValueError, match="unknown supervoxel parameters"):
        perception.segment_objects(s.points, supervoxel={"seed_resolutoin": 0.04})


def test_segmentation_ari_penalises_a_background_segment():
    """A segment made only of background points must lower the score.

    Truth: one object (points 0-99), 900 background points. Prediction: the
    object right, plus all the background put into a second "object". The
    index should be well below 1; with "no object" as just another class
    it is a perfect 1.0, because the background segment is a relabelling of
    the background class.
    """
    truth = np.r_[np.zeros(100, int), -np.ones(900, int)]
    predicted = np.r_[np.zeros(100, int), np.ones(900, int)]
    assert segmentation_ari(truth, predicted) < 0.5


def _flat_segment(z, n=400, side=0.1, seed=0):
    """A SegmentedObject of n points in a side x side square at height z over the plane z=0."""
    rng = np.random.default_rng(seed)
    points = np.column_stack(
        [rng.uniform(0, side, n), rng.uniform(0, side, n), np.full(n, z)]
    ).astype(np.float32)
    points[:, 2] += rng.normal(0, 0.001, n).astype(np.float32)
    return perception.SegmentedObject(
        np.arange(n), points, None, perception.object_properties(points), None, 0
    )


def _table():
    # z = 0 with the normal up, seen by a sensor above it.
    return perception.Plane(np.array([0, 0, 1, 0], np.float32), np.arange(10))


def test_the_segmentation_rule_refuses_table_pieces_and_keeps_a_flat_object():
    below = _flat_segment(-0.008)  # a strip of the table under its fitted plane
    assert "below the support plane" in SEGMENTATION_RULE.reason(below, planes=[_table()])
    # A knife lying on the table is an object to the segmentation, not to the replacement.
    knife = _flat_segment(0.004)
    assert SEGMENTATION_RULE.reason(knife, planes=[_table()]) is None
    assert "flat in the support plane" in ObjectRule().reason(knife, planes=[_table()])


def test_the_segmentation_rule_keeps_a_segment_over_the_table():
    # The upper part of an occluded object floats over the table; the segmentation keeps
    # it, the replacement's stricter rule does not.
    floating = _flat_segment(0.15)
    floating.points[:, 2] += np.linspace(0, 0.05, len(floating.points), dtype=np.float32)
    assert SEGMENTATION_RULE.reason(floating, planes=[_table()]) is None
    assert "not standing" in ObjectRule().reason(floating, planes=[_table()])


def test_a_table_strip_is_too_large():
    strip = _flat_segment(0.03, side=0.8)
    assert "too large" in SEGMENTATION_RULE.reason(strip, planes=[])


def test_rejected_clusters_carry_their_reason(scene):
    s = scene("tabletop")
    everything = perception.segment_objects(s.points, s.colors, object_rule=None, describe=False)
    strict = ObjectRule(min_points=100, max_size=0.05, max_support_gap=None)
    seg = perception.segment_objects(s.points, s.colors, object_rule=strict, describe=False)
    assert len(seg.objects) + len(seg.rejected) == len(everything.objects)
    assert seg.rejected and all("too large" in reason for _, reason in seg.rejected)
    assert everything.rejected == []


def test_bad_rule_and_plane_parameters_raise(scene):
    s = scene("tabletop")
    with pytest.raises(TypeError, match="object_rule"):
        perception.segment_objects(s.points, object_rule="strict")
    with pytest.raises(TypeError, match="supports_only"):
        perception.segment_objects(s.points, supports_only=1)
    with pytest.raises(TypeError, match="adapt_texlet_cell"):
        perception.segment_objects(s.points, adapt_texlet_cell="yes")
    with pytest.raises(ValueError, match="max_support_gap"):
        ObjectRule(max_support_gap=-0.01)


def test_every_plane_found_is_removed_without_supports_only(scene):
    s = scene("tabletop")
    supports = perception.segment_objects(s.points, describe=False)
    classic = perception.segment_objects(s.points, describe=False, supports_only=False)
    found = perception.remove_planes(s.points)
    assert len(classic.planes) == len(found.planes)
    assert len(supports.planes) <= len(classic.planes)


def test_texlet_cell_grows_only_on_sparse_clouds():
    rng = np.random.default_rng(1)
    grid = np.stack(np.meshgrid(np.arange(20), np.arange(20)), -1).reshape(-1, 2)
    for spacing, grows in ((0.01, True), (0.002, False)):
        xy = (grid * spacing if spacing == 0.01 else rng.uniform(0, 0.2, (10000, 2))).astype(
            np.float32
        )
        points = np.column_stack([xy, np.full(len(xy), 0.8, np.float32)])
        patches = perception.texlets(points)
        fixed = perception.texlets(points, adapt_to_spacing=False)
        assert (patches.cell_size > 0.01) == grows
        if grows:
            assert len(patches) >= 4 and len(fixed) < 2
        else:
            np.testing.assert_array_equal(patches.positions, fixed.positions)
