"""The `affordpcl` command: verbs, JSON output, exit codes on bad input."""

import json
import subprocess
import sys

import numpy as np
import pytest

from affordpcl import Cloud, save_cloud
from affordpcl.cli import main
from affordpcl.sim import synthetic_scene


def _run(*args):
    return subprocess.run(
        [sys.executable, "-m", "affordpcl.cli", *args], capture_output=True, text=True, timeout=300
    )


def test_help_lists_the_verbs():
    result = _run("--help")
    assert result.returncode == 0
    for verb in ("demo", "segment"):
        assert verb in result.stdout


@pytest.fixture(scope="module")
def scene_file(tmp_path_factory):
    scene = synthetic_scene("tabletop")
    path = tmp_path_factory.mktemp("cli") / "scene.pcd"
    save_cloud(path, Cloud(scene.points, scene.colors))
    return path, scene


def test_segment_writes_the_documented_json(scene_file, tmp_path, capsys):
    path, scene = scene_file
    out = tmp_path / "objects.json"
    assert main(["segment", str(path), "--json", str(out)]) == 0
    payload = json.loads(out.read_text())
    assert set(payload) >= {"objects", "timings_ms"}
    assert len(payload["objects"]) == len(scene.object_labels)
    truth = scene.labels.reshape(-1)
    for obj in payload["objects"]:
        assert set(obj) >= {"indices", "centroid", "extent", "properties", "descriptor"}
        assert len(obj["descriptor"]) == 288  # the default descriptor, relations_convexity
        # Each object's indices point into the input cloud at one ground-truth object.
        labels, counts = np.unique(truth[obj["indices"]], return_counts=True)
        assert labels[np.argmax(counts)] in scene.object_labels
        assert counts.max() / counts.sum() > 0.95
    assert "objects" in capsys.readouterr().out


@pytest.mark.parametrize("content", [b"", b"garbage that is not a point cloud\n" * 4])
def test_segment_rejects_bad_files_with_exit_code_2(tmp_path, content):
    path = tmp_path / "bad.pcd"
    path.write_bytes(content)
    result = _run("segment", str(path))
    assert result.returncode == 2
    assert "bad.pcd" in result.stderr and "Traceback" not in result.stderr


def test_segment_missing_file(tmp_path):
    result = _run("segment", str(tmp_path / "nope.pcd"))
    assert result.returncode == 2
    assert "no such cloud file" in result.stderr


def test_segment_rejects_absurd_parameters(scene_file):
    result = _run("segment", str(scene_file[0]), "--voxel-size", "-1")
    assert result.returncode == 2
    assert "voxel_size" in result.stderr


def test_segment_tuning_flags_and_png(scene_file, tmp_path, capsys):
    path, scene = scene_file
    png = tmp_path / "segments.png"
    out = tmp_path / "objects.json"
    args = ["segment", str(path), "--json", str(out), "--png", str(png), "--texlet-cell", "0.02"]
    assert main([*args, "--max-planes", "1", "--min-points", "150", "--max-size", "0.5"]) == 0
    assert png.stat().st_size > 0
    payload = json.loads(out.read_text())
    assert len(payload["objects"]) == len(scene.object_labels)
    assert len(payload["planes"]) == 1
    # An object bound below every object's size leaves none, and says why.
    assert main(["segment", str(path), "--max-size", "0.031"]) == 0
    printed = capsys.readouterr().out
    assert " 0 objects" in printed and "too large for an object" in printed


@pytest.mark.parametrize(
    "flag, value, message",
    [
        ("--max-planes", "-1", "max_planes"),
        ("--min-points", "0", "min_points"),
        ("--min-size", "0.7", "min_size"),
        ("--texlet-cell", "0", "texlet_cell_size"),
    ],
)
def test_segment_rejects_bad_tuning_flags(scene_file, flag, value, message):
    result = _run("segment", str(scene_file[0]), flag, value)
    assert result.returncode == 2
    assert message in result.stderr and "Traceback" not in result.stderr


def test_demo_replaces_the_missing_bowl_and_the_robot_uses_it(cli_builtin, tmp_path, capsys):
    """The main job on the built-in default: a kitchen without a bowl, the plan's container
    chosen among unknown objects, the cube put into it, judged by the simulator."""
    from affordpcl.kitchen_job import CONTAINER_KINDS

    png, js = tmp_path / "demo.png", tmp_path / "demo.json"
    assert main(["demo", "--png", str(png), "--json", str(js), "--no-progress"]) == 0
    printed = capsys.readouterr().out
    assert "replacing the bowl" in printed and "plan: solved" in printed
    assert "the cube rests in the chosen container" in printed
    assert png.stat().st_size > 30_000
    payload = json.loads(js.read_text())
    assert payload["status"] == "solved" and payload["execution"]["success"] is True
    replacement = payload["replacement"]["container"]
    chosen = replacement["chosen"]
    assert payload["truth"][str(chosen)] in CONTAINER_KINDS  # the truth of the chosen one
    assert [c["similarity"] for c in replacement["candidates"]] == sorted(
        (c["similarity"] for c in replacement["candidates"]), reverse=True
    )
    # Every segment is one kitchen object (IoU >= 0.5), one to one: four segments for the
    # pitcher, the toy and the two cans; the fork lying flat is not segmented
    # (test_kitchen.py::test_every_object_of_the_demo_kitchen_is_segmented).
    candidates = replacement["candidates"]
    assert len(candidates) == len(payload["truth"]) == 4
    assert sorted(payload["truth"].values()) == ["can", "can", "pitcher", "toy"]
    # The ranking: the pitcher first and alone accepted, on the need drop_into, with the
    # confidence the model gives it (measured 0.955; S over the one need is that confidence).
    assert replacement["needs"] == ["drop_into"]
    first, others = candidates[0], candidates[1:]
    assert first["object"] == chosen and payload["truth"][str(chosen)] == "pitcher"
    assert first["accept"] and first["missing"] == []
    assert first["confidence"]["drop_into"] == pytest.approx(0.955, abs=0.03)
    assert first["similarity"] == pytest.approx(first["confidence"]["drop_into"], abs=1e-12)
    assert replacement["confidence"] == pytest.approx(first["similarity"], abs=1e-12)
    for other in others:
        assert not other["accept"] and other["missing"] == ["drop_into"]
        assert other["confidence"]["drop_into"] < replacement["threshold"]
        assert other["similarity"] <= 0.0 and other["reason"] == "does not afford drop_into"
        # Presence ranks the same way: every other object is far less of a container.
        assert other["presence"]["drop_into"] < 0.5 * first["presence"]["drop_into"]
