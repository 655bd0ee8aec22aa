"""The whole pipeline on the built-in pybullet scene, scored against the renderer's ground truth."""

import numpy as np
import pytest

from affordpcl.evaluate import match_objects, segmentation_ari
from affordpcl.perception import segment_objects
from affordpcl.sim import default_scene


@pytest.fixture(scope="module", params=[False, True], ids=["noise-free", "kinect-noise"])
def rendered(request):
    with default_scene(0, noise_free=not request.param) as scene:
        frame = scene.render()
        objects = set(scene.object_body_ids)
        names = dict(scene.objects)
    truth = np.where(np.isin(frame.labels(), list(objects)), frame.labels(), -1)
    return request.param, frame, truth, names


def _score(frame, truth, **kwargs):
    segmentation = segment_objects(frame.points, frame.colors, **kwargs)
    predicted = segmentation.labels(truth.size)
    predicted[predicted < 0] = -1
    return segmentation, segmentation_ari(truth, predicted), match_objects(truth, predicted)


#: Fewer points than ObjectRule()'s min_points: a fragment, which replacement never chooses.
FRAGMENT_POINTS = 200


def _check_one_to_one(segmentation, truth, matches, names, n_objects):
    """Each object's best segment is its own, and every other segment is a fragment lying
    inside one object: the segment count is the objects plus the fragments, nothing else.
    Returns the fragments' sizes."""
    segments = [m.predicted_id for m in matches]
    assert -1 not in segments, {names[m.truth_id] for m in matches if m.predicted_id < 0}
    assert len(set(segments)) == n_objects, [(names[m.truth_id], m.predicted_id) for m in matches]
    fragments = []
    for k, obj in enumerate(segmentation.objects):
        if k in segments:
            continue
        owners, counts = np.unique(truth[obj.indices], return_counts=True)
        inside = counts[owners >= 0]
        # Small, and the points that lie on an object lie on one object, and are most of it
        # (the rest are mixed depth-edge pixels with no object).
        assert len(obj.indices) < FRAGMENT_POINTS and len(inside) == 1, (
            f"segment {k}: {len(obj.indices)} points over {dict(zip(owners, counts))}"
        )
        assert inside[0] >= 0.9 * len(obj.indices), dict(zip(owners, counts))
        fragments.append(len(obj.indices))
    assert len(segmentation.objects) == n_objects + len(fragments)
    return fragments


def test_default_pipeline_finds_every_object(rendered):
    """Seven objects, seven segments one to one (plus, with Kinect noise, the teddy's one
    105-point fragment). Measured IoUs: noise-free min 0.972 (small cube), median 0.998;
    noisy min 0.863 (the teddy, less its fragment), median 0.972; ARI 0.998 and 0.967."""
    noisy, frame, truth, names = rendered
    segmentation, ari, matches = _score(frame, truth)
    assert ari >= (0.96 if noisy else 0.99)
    assert len(matches) == len(names) == 7
    fragments = _check_one_to_one(segmentation, truth, matches, names, len(names))
    assert len(fragments) <= (1 if noisy else 0), fragments
    ious = {names[m.truth_id]: round(m.iou, 3) for m in matches}
    assert min(ious.values()) >= (0.85 if noisy else 0.96), ious
    assert np.median(list(ious.values())) >= (0.96 if noisy else 0.99), ious
    for obj in segmentation.objects:
        assert obj.descriptor.shape == (288,)  # the default descriptor, as models use
        if obj.n_texlets >= 2:
            assert obj.descriptor.sum() == pytest.approx(1.0, abs=1e-5)


@pytest.mark.parametrize("method", ["euclidean", "organized"])
def test_distance_clustering_merges_only_the_touching_pair(rendered, method):
    """Distance alone cannot split the small cube from the box it touches; all else is found."""
    noisy, frame, truth, names = rendered
    _, _, matches = _score(frame, truth, cluster_method=method)
    by_name = {names[m.truth_id]: m for m in matches}
    assert by_name["small_cube"].predicted_id == by_name["box"].predicted_id
    # Score the rest with the touching pair counted as one object.
    merged = truth.copy()
    small = next(k for k, v in names.items() if v == "small_cube")
    box = next(k for k, v in names.items() if v == "box")
    merged[merged == small] = box
    segmentation, ari, matches = _score(frame, merged, cluster_method=method)
    assert ari >= (0.9 if noisy else 0.94)  # measured 0.918-0.948
    fragments = _check_one_to_one(segmentation, merged, matches, names, len(names) - 1)
    assert len(fragments) <= (1 if method == "organized" else 0), fragments
    # measured min IoU 0.881 (the teddy, organized, noisy), 0.958 for every other object
    assert min(m.iou for m in matches) >= 0.85
    assert sorted(m.iou for m in matches)[1] >= 0.94


def test_planes_are_table_and_floor(rendered):
    _, frame, _, _ = rendered
    segmentation = segment_objects(frame.points, frame.colors)
    assert len(segmentation.planes) == 2
    rotation = frame.camera_pose[:3, :3]
    for plane in segmentation.planes:
        # Both planes are horizontal in the world: their normals point up (+z world).
        world_normal = rotation @ plane.normal
        assert abs(world_normal[2]) > np.cos(np.deg2rad(1.0))
