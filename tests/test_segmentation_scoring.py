"""Segmentation scoring: score_segmentation on hand-built frames with known answers, the PCD
label reader, and `affordpcl evaluate-segmentation` on written and on real mOSD frames."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from affordpcl.cli import main
from affordpcl.evaluate.segmentation import score_segmentation, segmentation_ari, truth_parts
from affordpcl.evaluate.segmentation_frames import (
    Category,
    frame_category,
    labelled_frames,
    parse_categories,
)
from affordpcl.sim import synthetic_scene

MOSD = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "real" / "mosd_learn"


def _strict_json(path):
    """The JSON document at path; NaN or Infinity in it fail the test."""

    def refuse(constant):
        raise AssertionError(f"{path} holds {constant}, which is not JSON")

    return json.loads(Path(path).read_text(), parse_constant=refuse)


# --- a hand-built frame: every count known -------------------------------------------------------


def _frame():
    """(raw mOSD truth, predicted segments) of a frame where every outcome is known.

    Part 20 is split (300 + 100 of its 400 points), parts 30 and 31 are merged into one
    segment, part 40 is too small to score, part 50 loses half to a plane and a third to
    a segment that is mostly table (a false object), and a segment of table alone is a
    second false object. Five points without depth sit in segment 0 and must not count.
    """
    pieces = [  # (truth label, predicted segment, points)
        (0, 0, 5),
        (20, 0, 300),
        (20, 1, 100),
        (30, 2, 300),
        (31, 2, 250),
        (40, 3, 100),
        (50, -2, 150),
        (50, 4, 100),
        (50, -1, 50),
        (1, 4, 200),
        (1, 5, 50),
        (1, -2, 50),
    ]
    truth = np.concatenate([np.full(n, t) for t, _, n in pieces])
    predicted = np.concatenate([np.full(n, p) for _, p, n in pieces])
    return truth, predicted


def test_a_hand_built_frame_scores_exactly():
    truth, predicted = _frame()
    score = score_segmentation(truth, predicted, convention="mosd")
    best = {m.truth_id: (m.predicted_id, m.iou, m.truth_size) for m in score.parts}
    assert best == {
        20: (0, 0.75, 400),
        30: (2, 300 / 550, 300),
        31: (2, 250 / 550, 250),
        50: (4, 100 / 500, 300),
    }
    assert score.found == (20, 30)
    assert score.mean_best_iou == pytest.approx((0.75 + 1.0 + 0.2) / 4)
    assert score.n_small_parts == 1  # part 40
    assert score.n_segments == 6
    assert score.over_segmented == (20,)
    assert score.under_segmented == (2,)
    assert score.false_objects == (4, 5)
    # The ARI over the points with truth: the five no-depth points are left out.
    parts = np.where(truth[5:] >= 10, truth[5:], -1)
    assert score.ari == pytest.approx(segmentation_ari(parts, predicted[5:]))

    payload = score.to_dict()
    assert payload["n_found"] == 2 and payload["n_parts"] == 4
    assert payload["parts"][0] == {"part": 20, "points": 400, "segment": 0, "iou": 0.75}


def test_the_iou_threshold_and_the_smallest_part_are_parameters():
    truth, predicted = _frame()
    strict = score_segmentation(truth, predicted, iou=0.8)
    assert strict.found == ()
    every_part = score_segmentation(truth, predicted, min_part_points=1)
    assert every_part.n_small_parts == 0 and 40 in every_part.found


def test_the_plain_convention_scores_label_zero_as_background():
    truth, predicted = _frame()
    # Relabelled: the table's 1 becomes 0 (background), the no-depth 0 stays background.
    plain = np.where(truth == 1, 0, truth)
    score = score_segmentation(plain, predicted, convention="plain")
    best = {m.truth_id: m.iou for m in score.parts}
    # Segment 0 now holds five background points too.
    assert best[20] == pytest.approx(300 / 405)
    assert score.false_objects == (4, 5)
    parts, has_truth = truth_parts(plain, "plain")
    assert has_truth.all() and (parts[plain == 0] == -1).all()


def test_points_a_segmenter_could_not_use_are_left_out():
    truth, predicted = _frame()
    valid = np.ones(truth.size, dtype=bool)
    valid[5:105] = False  # a hundred of part 20's points in segment 0, e.g. without depth
    score = score_segmentation(truth, predicted, valid=valid)
    best = {m.truth_id: (m.iou, m.truth_size) for m in score.parts}
    assert best[20] == (200 / 300, 300)


def test_a_frame_without_objects_has_no_iou_and_no_ari():
    truth = np.ones(500, dtype=np.uint32)  # table only
    score = score_segmentation(truth, np.full(500, -2))
    assert score.parts == () and score.mean_best_iou is None and score.ari is None


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"convention": "voc"}, "convention"),
        ({"iou": 0.0}, "iou"),
        ({"iou": 1.5}, "iou"),
        ({"min_part_points": 0}, "min_part_points"),
    ],
)
def test_bad_scoring_parameters_are_named(kwargs, message):
    truth, predicted = _frame()
    with pytest.raises(ValueError, match=message):
        score_segmentation(truth, predicted, **kwargs)


def test_truth_must_be_integer_labels():
    with pytest.raises(TypeError, match="integer"):
        score_segmentation(np.zeros(3), np.zeros(3, dtype=int))
    with pytest.raises(ValueError, match=">= 0"):
        score_segmentation(np.array([-1, 20, 20]), np.zeros(3, dtype=int))


# --- categories and frame lists ------------------------------------------------------------------


def test_categories_come_from_the_number_ending_a_file_name():
    assert parse_categories("boxes:0-16, stacked boxes:17-24") == (
        Category("boxes", 0, 16),
        Category("stacked boxes", 17, 24),
    )
    for bad in ("boxes", "boxes:3-1", "boxes:a-b"):
        with pytest.raises(ValueError, match="name:first-last"):
            parse_categories(bad)
    # By default mOSD's, per split.
    assert frame_category("x/learn16.pcd") == "boxes"
    assert frame_category("x/learn17.pcd") == "stacked boxes"
    assert frame_category("x/test17.pcd") == "stacked boxes"
    assert frame_category("x/test60.pcd") == "complex"
    assert frame_category("x/learn60.pcd") is None
    assert frame_category("x/scene.pcd") is None
    assert frame_category("x/scan7.pcd", (Category("mine", 5, 9),)) == "mine"
    assert frame_category("x/learn3.pcd", ()) is None


def test_a_directory_lists_its_frames_in_number_order(tmp_path):
    for name in ("learn10.pcd", "learn2.pcd", "notes.txt", "learn1.pcd"):
        (tmp_path / name).write_text("")
    assert [Path(p).name for p in labelled_frames([tmp_path])] == [
        "learn1.pcd",
        "learn2.pcd",
        "learn10.pcd",
    ]


# --- labelled PCD files ------------------------------------------------------------------------


def _write_labelled_pcd(path, points, colors, labels, *, data="binary"):
    """A PCD with mOSD's fields (label x y z rgba), organized when points is (H, W, 3)."""
    height, width = points.shape[:2] if points.ndim == 3 else (1, len(points))
    points, colors = points.reshape(-1, 3), colors.reshape(-1, 3).astype(np.uint32)
    rgba = (255 << 24) | (colors[:, 0] << 16) | (colors[:, 1] << 8) | colors[:, 2]
    header = (
        "VERSION 0.7\nFIELDS label x y z rgba\nSIZE 4 4 4 4 4\nTYPE U F F F U\nCOUNT 1 1 1 1 1\n"
        f"WIDTH {width}\nHEIGHT {height}\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {len(points)}\n"
        f"DATA {data}\n"
    )
    if data == "ascii":
        rows = [
            f"{lab} {x} {y} {z} {c}"
            for lab, (x, y, z), c in zip(labels.reshape(-1), points.tolist(), rgba)
        ]
        Path(path).write_text(header + "\n".join(rows) + "\n")
        return
    record = np.dtype([("label", "<u4"), ("xyz", "<f4", 3), ("rgba", "<u4")])
    table = np.zeros(len(points), dtype=record)
    table["label"], table["xyz"], table["rgba"] = labels.reshape(-1), points, rgba
    Path(path).write_bytes(header.encode() + table.tobytes())


def test_the_label_field_reads_alike_from_ascii_and_binary_files(tmp_path):
    from affordpcl.evaluate._pcd_field import read_pcd_field

    points = np.arange(18, dtype=np.float32).reshape(6, 3)
    colors = np.full((6, 3), 7, dtype=np.uint8)
    labels = np.array([0, 1, 20, 20, 4294967295, 31], dtype=np.uint32)
    for data in ("ascii", "binary"):
        path = tmp_path / f"{data}.pcd"
        _write_labelled_pcd(path, points, colors, labels, data=data)
        assert read_pcd_field(str(path), "label").tolist() == labels.tolist()
        with pytest.raises(ValueError, match="no field 'intensity'"):
            read_pcd_field(str(path), "intensity")
        with pytest.raises(ValueError, match="not an integer label"):
            read_pcd_field(str(path), "z")
    truncated = tmp_path / "truncated.pcd"
    truncated.write_bytes((tmp_path / "binary.pcd").read_bytes()[:-10])
    with pytest.raises(ValueError, match="truncated"):
        read_pcd_field(str(truncated), "label")


def test_the_label_field_of_a_compressed_file(tmp_path):
    """binary_compressed: fields one after another in one LZF block, here hand-encoded with
    a short and a long back-reference that overlap their own output (runs of one label)."""
    from affordpcl.evaluate._pcd_field import read_pcd_field

    labels = [20, 20, 20, 20, 20, 7, 7, 7, 7, 7, 7, 7, 7]  # 13 points
    xyz = np.arange(39, dtype="<f4").tobytes()
    block = bytes([3, 20, 0, 0, 0])  # a literal run: label 20
    block += bytes([0xE0, 16 - 9, 3])  # long copy: 16 bytes from 4 back (four more 20s)
    block += bytes([3, 7, 0, 0, 0])  # label 7
    block += bytes([0xE0, 28 - 9, 3])  # 28 bytes from 4 back (seven more 7s)
    for start in range(0, len(xyz), 32):  # the coordinates as literal runs of <= 32 bytes
        chunk = xyz[start : start + 32]
        block += bytes([len(chunk) - 1]) + chunk
    raw_size = 4 * len(labels) + len(xyz)
    header = (
        "VERSION 0.7\nFIELDS label x y z\nSIZE 4 4 4 4\nTYPE U F F F\nCOUNT 1 1 1 1\n"
        "WIDTH 13\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 13\nDATA binary_compressed\n"
    )
    path = tmp_path / "compressed.pcd"
    sizes = np.array([len(block), raw_size], dtype="<u4").tobytes()
    path.write_bytes(header.encode() + sizes + block)
    assert read_pcd_field(str(path), "label").tolist() == labels
    path.write_bytes(header.encode() + sizes + block[:7])
    with pytest.raises(ValueError, match="truncated"):
        read_pcd_field(str(path), "label")


@pytest.fixture(scope="module")
def simulated_frame(tmp_path_factory):
    """The simulated tabletop as a labelled PCD: its objects' ids, 0 everywhere else."""
    scene = synthetic_scene("tabletop")
    labels = np.where(np.isin(scene.labels, scene.object_labels), scene.labels, 0)
    path = tmp_path_factory.mktemp("frames") / "tabletop.pcd"
    _write_labelled_pcd(path, scene.points, scene.colors, labels.astype(np.uint32))
    return path, scene


def test_the_verb_finds_every_object_of_a_simulated_frame(simulated_frame, tmp_path, capsys):
    path, scene = simulated_frame
    out, plots = tmp_path / "scores.json", tmp_path / "plots"
    argv = ["evaluate-segmentation", str(path), "--truth-convention", "plain", "--no-progress"]
    assert main([*argv, "--json", str(out), "--plots", str(plots)]) == 0
    payload = _strict_json(out)
    assert set(payload) == {"frames", "total", "categories", "parameters"}
    total = payload["total"]
    assert total["frames"] == 1 and total["parts"] == len(scene.object_labels)
    assert total["found"] == total["parts"]
    assert total["false_objects"] == 0 and total["over_segmented"] == 0
    assert total["mean_ari"] > 0.9
    assert payload["categories"] == {}  # "tabletop" names no number
    assert payload["parameters"]["convention"] == "plain"
    assert payload["parameters"]["segment_objects"]["object_rule"]["min_points"] > 0
    frame = payload["frames"][0]
    assert frame["frame"] == "tabletop.pcd" and frame["time_ms"] > 0
    assert (plots / "tabletop.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "[total]" in capsys.readouterr().out


def test_unorganized_frames_categories_and_max_frames(simulated_frame, tmp_path, capsys):
    _, scene = simulated_frame
    labels = np.where(np.isin(scene.labels, scene.object_labels), scene.labels, 0)
    finite = np.isfinite(scene.points).all(axis=2)
    frames = tmp_path / "frames"
    frames.mkdir()
    for name in ("scan1.pcd", "scan2.pcd"):
        _write_labelled_pcd(
            frames / name,
            scene.points[finite],
            scene.colors[finite],
            labels[finite].astype(np.uint32),
        )
    out, plots = tmp_path / "scores.json", tmp_path / "plots"
    argv = ["evaluate-segmentation", str(frames), "--truth-convention", "plain", "--no-progress"]
    argv += ["--categories", "first:1-1,second:2-2", "--max-frames", "1"]
    assert main([*argv, "--json", str(out), "--plots", str(plots)]) == 0
    payload = _strict_json(out)
    assert [f["frame"] for f in payload["frames"]] == ["scan1.pcd"]
    assert list(payload["categories"]) == ["first"]
    assert payload["parameters"]["categories"] == [["first", 1, 1], ["second", 2, 2]]
    total = payload["total"]
    assert total["found"] == total["parts"] == len(scene.object_labels)
    assert (plots / "scan1.png").exists()  # projected along z: the cloud has no pixel grid
    capsys.readouterr()


# --- bad input: exit 2, one line ---------------------------------------------------------------


def _fails(argv, capsys, expected):
    assert main(["evaluate-segmentation", *argv, "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expected in err[0], err


def test_bad_input_exits_2_with_one_line(simulated_frame, tmp_path, capsys):
    path = str(simulated_frame[0])
    _fails([str(tmp_path / "missing")], capsys, "no such file or directory")
    _fails([str(tmp_path)], capsys, "no .pcd file")
    _fails([path, "--truth-field", "intensity"], capsys, "no field 'intensity'")
    _fails([path, "--truth-field", "x"], capsys, "not an integer label")
    _fails([path, "--categories", "boxes"], capsys, "name:first-last")
    _fails([path, "--iou", "0"], capsys, "iou")
    _fails([path, "--max-frames", "0"], capsys, "--max-frames")
    notes = tmp_path / "notes.txt"
    notes.write_text("")
    _fails([str(notes)], capsys, "not a .pcd file")


# --- real frames: mOSD learn ----------------------------------------------------------------------


@pytest.fixture(scope="module")
def mosd():
    if not MOSD.is_dir():
        pytest.skip(f"the real frames are not beside this checkout ({MOSD})")
    return MOSD


def test_mosd_labels_align_with_the_points(mosd):
    """Label 0 means no depth: the reader's labels and load_cloud's points agree point by point."""
    from affordpcl import load_cloud
    from affordpcl.evaluate._pcd_field import read_pcd_field

    path = str(mosd / "learn30.pcd")
    labels = read_pcd_field(path, "label")
    finite = np.isfinite(load_cloud(path).flat_points()).all(axis=1)
    assert labels.size == finite.size == 640 * 480
    assert np.array_equal(labels != 0, finite)
    assert sorted(set(labels.tolist())) == [0, 1, 20, 30, 31]


def test_the_verb_on_real_mosd_frames(mosd, tmp_path):
    out, plots = tmp_path / "mosd.json", tmp_path / "plots"
    argv = ["evaluate-segmentation", str(mosd / "learn0.pcd"), str(mosd / "learn30.pcd")]
    assert main([*argv, "--no-progress", "--json", str(out), "--plots", str(plots)]) == 0
    payload = _strict_json(out)
    # The parts of >= 200 points follow from the ground truth alone.
    assert [f["n_parts"] for f in payload["frames"]] == [2, 3]
    assert set(payload["categories"]) == {"boxes", "occluded"}
    total = payload["total"]
    assert total["parts"] == 5 and 0 <= total["found"] <= 5
    assert all(-1 <= f["ari"] <= 1 for f in payload["frames"])
    assert sorted(p.name for p in plots.iterdir()) == ["learn0.png", "learn30.png"]
