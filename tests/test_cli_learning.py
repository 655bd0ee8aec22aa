"""The learning verbs: train -> predict round trip, evaluate's JSON and figures, bad input."""

import json
import os
import re
import subprocess
import sys

import numpy as np
import pytest

from affordpcl import Cloud, save_cloud
from affordpcl.cli import main
from affordpcl.corpus import AFFORDANCES

PICK = ["pick_null", "pick_place_null", "place_null", "drop_null"]
# Three families far apart in shape: closed boxes, open cups and long thin blades.
FAMILIES = {
    "box": PICK,
    "cup": ["pour_into", "drop_into", "stir_null", *PICK],
    "blade": ["cut_with", "stir_with", *PICK],
}


def _box(sx, sy, sz):
    corners = np.array([[x, y, z] for x in (0, sx) for y in (0, sy) for z in (0, sz)])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    return corners, [(a, b, c) for a, b, c, d in quads] + [(a, c, d) for a, b, c, d in quads]


def _cup(radius, height, n=24):
    """An open cylinder with a bottom: a cup without its handle."""
    angles = np.linspace(0, 2 * np.pi, n, endpoint=False)
    ring = np.c_[radius * np.cos(angles), radius * np.sin(angles)]
    vertices = np.vstack([np.c_[ring, np.zeros(n)], np.c_[ring, np.full(n, height)], [[0, 0, 0]]])
    faces = []
    for k in range(n):
        j = (k + 1) % n
        faces += [(k, j, n + j), (k, n + j, n + k), (2 * n, j, k)]
    return vertices, faces


def _write_obj(path, vertices, faces):
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = [f"v {x:.5f} {y:.5f} {z:.5f}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    path.write_text("\n".join(lines) + "\n")


def write_tiny_corpus(root, sizes=(1.0, 1.3)):
    """Two objects per family, their proportions scaled by `sizes`."""
    labels = {}
    for k, s in enumerate(sizes):
        meshes = {
            "box": _box(0.10 * s, 0.07, 0.06),
            "cup": _cup(0.04 * s, 0.09),
            "blade": _box(0.22 * s, 0.025, 0.012),
        }
        for family, (vertices, faces) in meshes.items():
            object_id = f"{family}_{k}"
            _write_obj(root / object_id / "model.obj", vertices, faces)
            labels[object_id] = {"category": family, "affordances": FAMILIES[family]}
    (root / "labels.json").write_text(json.dumps(labels))
    return root


def _run(*args, cache):
    return subprocess.run(
        [sys.executable, "-m", "affordpcl.cli", *args],
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, "AFFORDPCL_CACHE": str(cache)},
    )


@pytest.fixture(scope="module")
def corpora(tmp_path_factory):
    base = tmp_path_factory.mktemp("corpora")
    return (
        write_tiny_corpus(base / "train"),
        write_tiny_corpus(base / "test", sizes=(1.15,)),
        base / "cache",
    )


@pytest.fixture(scope="module")
def model_file(corpora):
    train, _, cache = corpora
    out = train.parent / "model.npz"
    # Hyper-parameters that a leave-one-object-out run on this corpus found to separate it.
    code = main(
        [
            "train",
            "--corpus",
            str(train),
            "--out",
            str(out),
            "--views-per-object",
            "6",
            "--degree",
            "5",
            "--coef0",
            "0",
            "--nu",
            "0.1",
            "--cache-dir",
            str(cache),
            "--no-progress",
        ]
    )
    assert code == 0
    return out


def test_train_then_predict_round_trip(model_file, corpora, tmp_path, capsys):
    from affordpcl.affordance_model import load_affordance_model
    from affordpcl.perception import segment_objects
    from affordpcl.sim import synthetic_scene

    scene = synthetic_scene("tabletop")
    cloud = tmp_path / "scene.pcd"
    save_cloud(cloud, Cloud(scene.points, scene.colors))
    out = tmp_path / "predicted.json"
    assert main(["predict", str(model_file), str(cloud), "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    payload = json.loads(out.read_text())
    assert len(payload["objects"]) == len(scene.object_labels)
    # The CLI's confidences are the saved model's on the segmented objects' descriptors.
    model = load_affordance_model(model_file)
    assert model.metadata["corpora"] == ["train"] and model.training["params"]["degree"] == 5
    assert model.descriptor == "relations_convexity"
    predicted = model.predict_objects(segment_objects(scene.points, scene.colors))
    for obj, scores, present in zip(payload["objects"], predicted.confidences, predicted.presence):
        assert obj["confidence"] is not None
        np.testing.assert_allclose([obj["confidence"][a] for a in AFFORDANCES], scores)
        np.testing.assert_allclose([obj["presence"][a] for a in AFFORDANCES], present)
        assert all(0 < v < 1 for v in obj["presence"].values())
        assert all(0 <= v <= 1 for v in obj["confidence"].values())
    assert "affordances (confidence)" in printed


def test_predict_finds_the_affordances_of_unseen_objects_on_a_table(model_file, corpora, tmp_path):
    """Each test object (new proportions) seen on a table through the scene pipeline gets
    exactly its family's affordances."""
    from affordpcl.corpus import load_corpus
    from affordpcl.corpus.views import ViewParams, render_scene_view, view_poses

    for obj in load_corpus(corpora[1]):
        mesh = obj.load_mesh()
        pose = view_poses(mesh, params=ViewParams(n_views=3), seed=1)[1]
        cloud = tmp_path / f"{obj.id}.npy"
        np.save(cloud, render_scene_view(mesh, pose, seed=1).points)
        out = tmp_path / f"{obj.id}.json"
        assert main(["predict", str(model_file), str(cloud), "--json", str(out)]) == 0
        (found,) = json.loads(out.read_text())["objects"]
        assert set(found["affordances"]) == set(FAMILIES[obj.category]), obj.id
        assert found["affordances"] == [a for a, s in found["confidence"].items() if s > 0]


def test_train_selects_hyper_parameters_by_grouped_cv(corpora, tmp_path):
    train, _, cache = corpora
    out, js = tmp_path / "selected.npz", tmp_path / "train.json"
    assert (
        main(
            [
                "train",
                "--corpus",
                str(train),
                "--out",
                str(out),
                "--views-per-object",
                "3",
                "--cache-dir",
                str(cache),
                "--no-progress",
                "--json",
                str(js),
            ]
        )
        == 0
    )
    info = json.loads(js.read_text())["training"]
    assert set(info["selection"]["params"]) == {"degree", "coef0", "nu"}
    # Three families far apart in shape: the grouped CV similarity of the best point is high
    # (measured 0.967, at degree 2, coef0 0, nu 0.8), and the model written is its refit.
    assert info["selection"]["cv_similarity"] >= 0.93
    from affordpcl.learn import load_model

    params = load_model(out)[0].get_params()
    assert {k: params[k] for k in info["selection"]["params"]} == info["selection"]["params"]


def test_evaluate_writes_the_schema_and_the_figures(corpora, tmp_path, capsys):
    train, test, cache = corpora
    js, plots = tmp_path / "eval.json", tmp_path / "plots"
    assert (
        main(
            [
                "evaluate",
                "--train-corpus",
                str(train),
                "--test-corpus",
                str(test),
                "--runs",
                "2",
                "--views-per-object",
                "3",
                "--per-affordance",
                "5",
                "--json",
                str(js),
                "--plots",
                str(plots),
                "--cache-dir",
                str(cache),
                "--no-progress",
            ]
        )
        == 0
    )
    payload = json.loads(js.read_text())
    assert set(payload) >= {"objects", "affordances", "mean_similarity", "auc", "scenarios"}
    assert set(payload["objects"]) == {"box_0", "cup_0", "blade_0"}
    for entry in payload["objects"].values():
        assert -1 <= entry["similarity"] <= 1 and set(entry["confidence"]) == set(AFFORDANCES)
    assert set(payload["affordances"]) == set(AFFORDANCES)
    # No test object can pour from or be cut: those AUCs are undefined, not invented.
    assert payload["affordances"]["pour_from"]["auc"] is None
    assert 0 <= payload["auc"]["mean"] <= 1 and payload["auc"]["sd"] >= 0
    pngs = sorted(p.name for p in plots.iterdir())
    assert pngs == [
        "train_confusion.png",
        "train_reliability.png",
        "train_roc.png",
        "train_roc_per_affordance.png",
    ]
    assert all((plots / p).stat().st_size > 5000 for p in pngs)
    assert "object-wise similarity" in capsys.readouterr().out
    assert "metric_scale_objects" not in payload  # every test mesh is at metric scale


def test_metric_scale_test_objects_are_also_reported_apart(corpora, tmp_path, capsys):
    """A corpus mixing metric meshes with miniatures marked "metric_scale": false gets a
    second summary over its metric objects only, consistent with the whole one."""
    train, _, cache = corpora
    mixed = write_tiny_corpus(tmp_path / "mixed", sizes=(1.15,))
    _write_obj(mixed / "mini_box" / "model.obj", *_box(0.04, 0.028, 0.024))
    labels = json.loads((mixed / "labels.json").read_text())
    labels["mini_box"] = {"category": "box", "affordances": PICK, "metric_scale": False}
    (mixed / "labels.json").write_text(json.dumps(labels))
    js, plots = tmp_path / "eval.json", tmp_path / "plots"
    assert (
        main(
            [
                "evaluate",
                "--train-corpus",
                str(train),
                "--test-corpus",
                str(mixed),
                "--test-views",
                "single",
                "--runs",
                "2",
                "--views-per-object",
                "3",
                "--per-affordance",
                "5",
                "--json",
                str(js),
                "--plots",
                str(plots),
                "--cache-dir",
                str(cache),
                "--no-progress",
            ]
        )
        == 0
    )
    assert "metric-scale test objects only" in capsys.readouterr().out
    assert (plots / "train_metric_scale_roc_per_affordance.png").stat().st_size > 5000
    payload = json.loads(js.read_text())
    metric = payload["metric_scale_objects"]
    assert set(metric["objects"]) == {"box_0", "cup_0", "blade_0"}
    assert set(payload["objects"]) == {"box_0", "cup_0", "blade_0", "mini_box"}
    for object_id, entry in metric["objects"].items():
        assert entry["similarity"] == pytest.approx(payload["objects"][object_id]["similarity"])
    assert metric["mean_similarity"] == pytest.approx(
        np.mean([e["similarity"] for e in metric["objects"].values()])
    )
    assert metric["info"]["subset_of"] == payload["name"]


def test_a_test_object_the_robot_cannot_see_counts_as_nothing_predicted(corpora, tmp_path, capsys):
    # A 1 mm sheet lying on the table sits inside RANSAC's plane band in every view.
    train, _test, cache = corpora
    flat = tmp_path / "test_with_flat"
    write_tiny_corpus(flat, sizes=(1.15,))
    _write_obj(flat / "sheet" / "model.obj", *_box(0.12, 0.08, 0.001))
    labels = json.loads((flat / "labels.json").read_text())
    labels["sheet"] = {"category": "box", "affordances": PICK}
    (flat / "labels.json").write_text(json.dumps(labels))
    js = tmp_path / "eval.json"
    assert (
        main(
            [
                "evaluate",
                "--train-corpus",
                str(train),
                "--test-corpus",
                str(flat),
                "--runs",
                "2",
                "--views-per-object",
                "3",
                "--per-affordance",
                "5",
                "--json",
                str(js),
                "--cache-dir",
                str(cache),
                "--no-progress",
            ]
        )
        == 0
    )
    printed = capsys.readouterr().out
    assert "not found by the scene pipeline in any view" in printed
    payload = json.loads(js.read_text())
    assert payload["unseen_objects"] == ["sheet"]
    # One source of the number: Table 3 lists the sheet at S = 0, and its mean, the summary
    # line and the JSON agree.
    table3_sheet = [line for line in printed.splitlines() if line.split()[:1] == ["sheet"]]
    assert table3_sheet and any("+0.00" in line for line in table3_sheet)
    summary = re.search(r"mean object similarity (-?[0-9.]+)", printed)
    assert float(summary.group(1)) == pytest.approx(payload["mean_similarity"], abs=5e-4)
    assert payload["objects"]["sheet"]["similarity"] == 0.0
    found = [e["similarity"] for k, e in payload["objects"].items() if k != "sheet"]
    assert payload["mean_similarity"] == pytest.approx(sum(found) / 4)
    assert payload["mean_similarity_found"] == pytest.approx(sum(found) / 3)


def test_evaluate_without_test_corpus_leaves_one_object_out(corpora, tmp_path):
    train, _, cache = corpora
    js = tmp_path / "loo.json"
    assert (
        main(
            [
                "evaluate",
                "--train-corpus",
                str(train),
                "--runs",
                "1",
                "--views-per-object",
                "3",
                "--per-affordance",
                "5",
                "--json",
                str(js),
                "--cache-dir",
                str(cache),
                "--no-progress",
            ]
        )
        == 0
    )
    payload = json.loads(js.read_text())
    assert payload["protocol"] == "leave_one_object_out"
    assert len(payload["objects"]) == 6


def test_missing_corpus_directory_exits_2(tmp_path):
    result = _run(
        "train",
        "--corpus",
        str(tmp_path / "nowhere"),
        "--out",
        str(tmp_path / "m.npz"),
        cache=tmp_path,
    )
    assert result.returncode == 2
    assert "no such corpus directory" in result.stderr and "Traceback" not in result.stderr
    result = _run("evaluate", "--train-corpus", str(tmp_path / "nowhere"), cache=tmp_path)
    assert result.returncode == 2 and "nowhere" in result.stderr


def _rewrite_metadata(source, target, **changes):
    with np.load(source, allow_pickle=False) as archive:
        arrays = {k: archive[k] for k in archive.files}
    metadata = json.loads(str(arrays["metadata"]))
    metadata.update(changes)
    arrays["metadata"] = np.array(json.dumps(metadata))
    np.savez(target, **arrays)


@pytest.mark.parametrize(
    "changes, message",
    [({"format_version": 99}, "format version"), ({"descriptor_version": 0}, "descriptor version")],
)
def test_model_of_another_version_exits_2(model_file, tmp_path, changes, message):
    stale = tmp_path / "stale.npz"
    _rewrite_metadata(model_file, stale, **changes)
    cloud = tmp_path / "c.npy"
    np.save(cloud, np.random.default_rng(0).uniform(size=(500, 3)).astype(np.float32))
    result = _run("predict", str(stale), str(cloud), cache=tmp_path)
    assert result.returncode == 2
    # One error line (pybullet may print its build banner above it when a verb imports it).
    errors = [line for line in result.stderr.splitlines() if "error" in line]
    assert len(errors) == 1 and errors[0].startswith("affordpcl predict: error:")
    assert message in errors[0] and "retrain" in errors[0] and "Traceback" not in result.stderr


def test_bad_arguments_exit_2(model_file, tmp_path):
    result = _run(
        "predict", str(model_file), str(tmp_path / "none.pcd"), "--threshold", "1.5", cache=tmp_path
    )
    assert result.returncode == 2 and "--threshold" in result.stderr
    result = _run("evaluate", "--runs", "0", cache=tmp_path)
    assert result.returncode == 2 and "--runs" in result.stderr


def test_cached_model_is_trained_once_and_keyed_by_its_recipe(corpora, tmp_path):
    from affordpcl.affordance_model import cached_model
    from affordpcl.corpus import load_corpus
    from affordpcl.corpus.views import ViewParams

    corpus, views = load_corpus(corpora[0]), ViewParams(n_views=3)
    args = dict(name="tiny", view_params=views, cache_dir=tmp_path, progress=False)
    first = cached_model(corpus, params={"degree": 2.0}, **args)
    again = cached_model(corpus, params={"degree": 2.0}, **args)
    assert not first.cached and again.cached and first.path == again.path
    assert again.descriptor == "relations_convexity"
    X = np.random.default_rng(0).uniform(size=(5, 288))  # the default descriptor's size
    np.testing.assert_array_equal(
        first.estimator.predict_confidence(X), again.estimator.predict_confidence(X)
    )
    other = cached_model(corpus, params={"degree": 3.0}, **args)
    assert not other.cached and other.path != first.path
    # A damaged cache file is not an error: the model is trained again.
    with open(first.path, "wb") as stream:
        stream.write(b"not a model")
    assert not cached_model(corpus, params={"degree": 2.0}, **args).cached


def test_an_esf_model_predicts_from_esf_descriptors(corpora, tmp_path):
    from affordpcl.corpus import load_corpus
    from affordpcl.corpus.views import ViewParams, render_scene_view, view_poses

    train, test, cache = corpora
    model = tmp_path / "esf.npz"
    assert (
        main(
            [
                "train",
                "--corpus",
                str(train),
                "--out",
                str(model),
                "--descriptor",
                "esf",
                "--views-per-object",
                "3",
                "--degree",
                "2",
                "--coef0",
                "1",
                "--nu",
                "0.2",
                "--cache-dir",
                str(cache),
                "--no-progress",
            ]
        )
        == 0
    )
    mesh = load_corpus(test).objects["cup_0"].load_mesh()
    cloud = tmp_path / "cup.npy"
    np.save(
        cloud, render_scene_view(mesh, view_poses(mesh, params=ViewParams(n_views=2))[0]).points
    )
    out = tmp_path / "esf.json"
    assert main(["predict", str(model), str(cloud), "--json", str(out)]) == 0
    found = json.loads(out.read_text())["objects"][0]  # the largest segment
    assert found["confidence"] is not None and max(found["confidence"].values()) > 0


@pytest.mark.skipif(
    len(os.sched_getaffinity(0)) < 2 if hasattr(os, "sched_getaffinity") else os.cpu_count() < 2,
    reason="-j 2 is capped at the cores available, and one core makes it -j 1",
)
def test_evaluate_gives_identical_results_with_one_and_two_jobs(corpora, tmp_path):
    """Byte-identical JSON from -j 1 and -j 2, views rendered afresh by each (separate caches):
    OpenBLAS's sums depend on its thread count, which joblib's workers lower (issue 12)."""
    train, test, _ = corpora
    outputs = []
    for jobs in ("1", "2"):
        out = tmp_path / f"j{jobs}.json"
        arguments = ["--train-corpus", str(train), "--test-corpus", str(test)]
        arguments += ["--test-leave-one-out", "--runs", "2", "--views-per-object", "12"]
        arguments += ["--per-affordance", "20", "--json", str(out), "-j", jobs]
        arguments += ["--cache-dir", str(tmp_path / f"cache{jobs}"), "--no-progress"]
        assert main(["evaluate", *arguments]) == 0
        outputs.append(out.read_bytes())
    assert outputs[0] == outputs[1]
