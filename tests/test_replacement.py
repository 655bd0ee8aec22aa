"""Object replacement: the ranked candidates of a scene for what a plan needs (paper 1, 4.6).

The scenes are rendered by the simulator, whose segmentation mask says which segment is which
object; the model is the built-in one, trained once per session into a temporary cache
(conftest.py).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from affordpcl import Cloud, save_cloud
from affordpcl.cli import main
from affordpcl.perception import Plane, SegmentedObject, object_properties, segment_objects
from affordpcl.plausibility import ObjectRule
from affordpcl.replacement import find_replacements, resolve_needs


def _iou(indices, truth) -> float:
    overlap = np.intersect1d(indices, truth).size
    return overlap / (len(indices) + len(truth) - overlap)


def _object_named(candidate, masks) -> str:
    name, truth = max(masks.items(), key=lambda item: _iou(candidate.indices, item[1]))
    return name if _iou(candidate.indices, truth) >= 0.5 else "-"


def test_the_mug_replaces_the_missing_bowl(builtin, demo_scene):
    cloud, masks = demo_scene
    result = find_replacements(cloud, "bowl", model=builtin)
    assert result.kind == "bowl"
    assert set(result.needs) >= {"pour_into", "drop_into"}
    assert _object_named(result.choice, masks) == "mug"
    assert _iou(result.choice.indices, masks["mug"]) >= 0.95  # measured 0.979
    assert result.confidence == result.choice.similarity
    assert result.confidence == pytest.approx(0.85, abs=0.03)  # measured 0.849
    # Each need is confidently there (measured 0.955 drop_into, 0.988-0.993 the others).
    assert min(result.choice.confidence[a] for a in result.needs) >= 0.9
    # Eight segments: the seven objects one to one, and the teddy's 105-point fragment.
    named = [_object_named(c, masks) for c in result.candidates if c.plausible]
    assert sorted(named) == sorted(masks) and len(result.candidates) == len(masks) + 1
    # Ranked by S; only the mug is accepted, every other object says why not.
    similarities = [c.similarity for c in result.candidates]
    assert similarities == sorted(similarities, reverse=True)
    others = [c for c in result.candidates if c is not result.choice]
    assert not any(c.accept for c in others)
    # None of the others has any of the container's needs inferred.
    for need in ("pour_into", "drop_into", "stir_null"):
        assert all(c.confidence[need] == 0 for c in others), need
    assert all("pour_into" in c.reason or "not an object" in c.reason for c in others)


def test_the_teddys_fragment_is_reported_and_never_chosen(builtin, demo_scene):
    cloud, _ = demo_scene
    result = find_replacements(cloud, {"pick_null"}, model=builtin)
    fragments = [c for c in result.candidates if not c.plausible]
    assert fragments and all(c.reason.startswith("not an object: fragment") for c in fragments)
    assert result.chosen not in {c.object for c in fragments}


def test_nothing_in_the_scene_cuts_so_there_is_no_replacement(builtin, demo_scene):
    cloud, _ = demo_scene
    result = find_replacements(cloud, {"cut_with"}, model=builtin)
    assert result.chosen is None and result.choice is None and result.confidence == 0.0
    assert all(not c.accept and c.reason for c in result.candidates)


def test_candidates_carry_where_the_object_is(builtin, demo_scene):
    cloud, _masks = demo_scene
    result = find_replacements(cloud, "bowl", model=builtin)
    mug = result.choice
    points = cloud.flat_points()[mug.indices]
    np.testing.assert_allclose(mug.centroid, points.mean(axis=0), atol=1e-3)
    assert mug.axes.shape == (3, 3) and np.allclose(mug.axes @ mug.axes.T, np.eye(3), atol=1e-5)
    assert 0.08 < mug.extent[0] < 0.2  # the mug is about 12 cm across with its handle
    assert result.frame == "camera_optical"
    assert mug.confidence.keys() == mug.presence.keys()


def test_json_is_valid_and_sorted(builtin, demo_scene, tmp_path):
    cloud, _ = demo_scene
    payload = find_replacements(cloud, "bowl", model=builtin).to_json()
    text = json.dumps(payload, allow_nan=False)  # no NaN: a strict JSON reader accepts it
    data = json.loads(text)
    assert set(data) >= {"needs", "chosen", "candidates", "frame"}
    first = data["candidates"][0]
    assert set(first) >= {
        "object",
        "similarity",
        "accept",
        "reason",
        "confidence",
        "presence",
        "indices",
        "centroid",
        "extent",
        "axes",
    }
    assert data["chosen"] == first["object"]
    assert [c["similarity"] for c in data["candidates"]] == sorted(
        (c["similarity"] for c in data["candidates"]), reverse=True
    )


def test_a_segmentation_gives_the_same_answer_as_its_cloud(builtin, demo_scene):
    cloud, _ = demo_scene
    direct = find_replacements(cloud, "bowl", model=builtin)
    segmentation = segment_objects(cloud, describe=False)
    again = find_replacements(segmentation, "bowl", model=builtin, image_shape=cloud.shape)
    assert again.chosen == direct.chosen
    assert [c.similarity for c in again.candidates] == [c.similarity for c in direct.candidates]


def test_an_empty_table_is_an_answer_not_an_error(builtin):
    from affordpcl.sim import synthetic_scene

    scene = synthetic_scene("tabletop")
    no_objects = np.isin(scene.labels, scene.object_labels)
    points = np.where(no_objects[..., None], np.nan, scene.points).astype(np.float32)
    result = find_replacements(Cloud(points, scene.colors), "bowl", model=builtin)
    assert result.candidates == [] and result.chosen is None


def test_needs_are_checked_and_named():
    assert resolve_needs({"drop_into", "pour_into"}) == (("pour_into", "drop_into"), None)
    with pytest.raises(ValueError, match="unknown affordance pour_intoo.*valid: pour_into"):
        resolve_needs({"pour_intoo"})
    with pytest.raises(ValueError, match="bowll.*bowl"):
        resolve_needs("bowll")
    with pytest.raises(ValueError, match="empty"):
        resolve_needs(set())
    with pytest.raises(TypeError):
        resolve_needs(3)


@pytest.mark.parametrize(
    "bad",
    [dict(threshold=0.0), dict(threshold=1.5), dict(min_similarity=2.0), dict(threshold="high")],
)
def test_decision_parameters_are_checked(builtin, demo_scene, bad):
    cloud, _ = demo_scene
    with pytest.raises((ValueError, TypeError)):
        find_replacements(cloud, "bowl", model=builtin, **bad)


# ---------------------------------------------------------------- the plausibility rule


def _segment(points, indices=None) -> SegmentedObject:
    points = np.asarray(points, dtype=np.float32)
    indices = np.arange(len(points)) if indices is None else np.asarray(indices)
    return SegmentedObject(indices, points, None, object_properties(points), None, 0)


#: A table 1 m below the sensor's... side: y is down in the optical frame, so the plane
#: y = 0.3 with the normal towards the sensor is (0, -1, 0, 0.3).
TABLE = Plane(np.array([0.0, -1.0, 0.0, 0.3]), np.arange(10000))


def _box(size, *, bottom=0.3, n=2000, seed=0):
    """Points of an axis-aligned box standing on the table plane y = bottom."""
    rng = np.random.default_rng(seed)
    low = np.array([-size[0] / 2, bottom - size[1], 1.0 - size[2] / 2])
    return low + rng.uniform(size=(n, 3)) * np.asarray(size)


def test_a_cup_sized_box_on_the_table_is_an_object():
    assert ObjectRule().reason(_segment(_box((0.08, 0.1, 0.08))), planes=[TABLE]) is None


@pytest.mark.parametrize(
    "points, planes, expected",
    [
        (_box((0.08, 0.1, 0.08), n=150), [TABLE], "fragment: 150 points"),
        (_box((0.015, 0.015, 0.015)), [TABLE], "too small"),
        (_box((0.9, 0.05, 0.05)), [TABLE], "too large"),
        (_box((0.08, 0.1, 0.08), bottom=0.2), [TABLE], "not standing on the support plane"),
        (_box((0.2, 0.005, 0.2), bottom=0.302), [TABLE], "flat in the support plane"),
        (_box((0.08, 0.1, 0.08), bottom=0.5), [TABLE], "below the support plane"),
    ],
)
def test_what_is_not_an_object_says_why(points, planes, expected):
    assert expected in ObjectRule().reason(_segment(points), planes=planes)


def test_an_object_touching_the_image_border_is_cut():
    points = _box((0.08, 0.1, 0.08))
    inside = np.arange(len(points)) * 0 + 100 * 640 + 320  # pixels in the middle
    border = inside.copy()
    border[0] = 5 * 640 + 0  # one point in column 0
    rule = ObjectRule()
    assert rule.reason(_segment(points, inside), image_shape=(480, 640)) is None
    assert (
        rule.reason(_segment(points, border), image_shape=(480, 640)) == "cut by the image border"
    )


def test_the_rule_checks_its_bounds():
    with pytest.raises(ValueError, match="min_size"):
        ObjectRule(min_size=0.5, max_size=0.4)
    with pytest.raises(ValueError, match="min_points"):
        ObjectRule(min_points=0)


# ---------------------------------------------------------------- the verb


def test_replace_verb_prints_the_ranking_and_writes_json_and_png(
    cli_builtin, demo_scene, tmp_path, capsys
):
    cloud, _ = demo_scene
    path = tmp_path / "scene.pcd"
    save_cloud(path, cloud)
    js, png = tmp_path / "r.json", tmp_path / "r.png"
    assert (
        main(["replace", str(path), "--missing", "bowl", "--json", str(js), "--png", str(png)]) == 0
    )
    printed = capsys.readouterr().out
    assert "replacement: object" in printed and "rank" in printed
    payload = json.loads(js.read_text())
    assert payload["chosen"] is not None and payload["kind"] == "bowl"
    assert png.stat().st_size > 10000
    assert main(["replace", str(path), "--needs", "cut_with", "--json", str(js)]) == 0
    assert json.loads(js.read_text())["chosen"] is None
    assert "no replacement" in capsys.readouterr().out


@pytest.mark.parametrize(
    "args, message",
    [
        (["--needs", "pour_intoo"], "valid: pour_into"),
        (["--missing", "bowll"], "bowl"),
        (["--needs", "pour_into", "--memory", "x.json"], "--memory goes with --missing"),
        (["--needs", "pour_into", "--threshold", "2"], "threshold"),
    ],
)
def test_replace_verb_refuses_bad_input_in_one_line(
    cli_builtin, demo_scene, tmp_path, capsys, args, message
):
    path = tmp_path / "scene.npy"
    np.save(path, demo_scene[0].points)
    assert main(["replace", str(path), *args]) == 2
    error = capsys.readouterr().err.strip()
    assert "\n" not in error and message in error
