"""Object corpora: labels.json validation, OBJ meshes, and the real shared corpus."""

import json
from pathlib import Path

import numpy as np
import pytest

from affordpcl.corpus import AFFORDANCES, encode_affordances, load_corpus, read_mesh

SHARED_CORPUS = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "objects"

CUBE_OBJ = """# unit cube, quads
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
f 1 2 3 4
f 5/1 6/1 7/1 8/1
f 1//1 2//1 6//1 5//1
f -6 -5 -1 -2
f 3 4 8 7
f 4 1 5 8
"""


def _corpus(tmp_path, entries, meshes=None):
    for name, text in (meshes or {"cube/mesh.obj": CUBE_OBJ}).items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text)
    (tmp_path / "labels.json").write_text(json.dumps(entries))
    return tmp_path


def test_obj_polygons_become_triangle_fans(tmp_path):
    (tmp_path / "cube.obj").write_text(CUBE_OBJ)
    mesh = read_mesh(tmp_path / "cube.obj")
    assert mesh.vertices.shape == (8, 3)
    assert mesh.faces.shape == (12, 3)  # 6 quads
    # f -6 -5 -1 -2 after 8 vertices is 2 3 7 6 counted from 0: the fan (2 3 7), (2 7 6).
    np.testing.assert_array_equal(mesh.faces[6:8], [[2, 3, 7], [2, 7, 6]])
    np.testing.assert_allclose(mesh.extent, [1, 1, 1])


@pytest.mark.parametrize(
    "text, message",
    [
        ("v 0 0\nf 1 1 1\n", "three numbers"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "refers to no vertex"),
        ("v 0 0 0\nv 1 0 0\nf 1 2\n", "at least three"),
        ("v 0 0 0\nf a b c\n", "bad face index"),
        ("# nothing\n", "no triangles"),
    ],
)
def test_corrupt_obj_files(tmp_path, text, message):
    (tmp_path / "bad.obj").write_text(text)
    with pytest.raises(ValueError, match=message):
        read_mesh(tmp_path / "bad.obj")


def test_binary_garbage_and_missing_mesh(tmp_path):
    (tmp_path / "bin.obj").write_bytes(bytes(range(256)) * 4)
    with pytest.raises(ValueError, match="not a text OBJ"):
        read_mesh(tmp_path / "bin.obj")
    with pytest.raises(FileNotFoundError):
        read_mesh(tmp_path / "nope.obj")


def test_a_valid_corpus_and_rescaling(tmp_path):
    root = _corpus(
        tmp_path,
        {
            "cube": {
                "category": "box",
                "affordances": ["pick_null", "place_null"],
                "scale_m": 0.1,
                "source": "test",
            },
            "raw": {
                "mesh": "cube/mesh.obj",
                "affordances": ["drop_null"],
                "scale_m": 3.0,
                "metric_scale": False,
            },
        },
    )
    corpus = load_corpus(root)
    assert list(corpus.objects) == ["cube", "raw"]
    cube = corpus.objects["cube"]
    assert cube.category == "box" and cube.info == {"source": "test"}
    np.testing.assert_allclose(cube.load_mesh().extent.max(), 0.1)
    # Not metric: the mesh keeps its own size whatever scale_m says.
    np.testing.assert_allclose(corpus.objects["raw"].load_mesh().extent.max(), 1.0)
    assert corpus.labels().shape == (2, len(AFFORDANCES))
    assert corpus.labels()[0].tolist() == encode_affordances(["pick_null", "place_null"]).tolist()


@pytest.mark.parametrize(
    "entry, message",
    [
        ({"affordances": ["pour_intoo"]}, "cube: unknown affordance 'pour_intoo'"),
        ({"affordances": ["cut_with", "cut_with"]}, "listed twice"),
        ({"affordances": "cut_with"}, "list of names"),
        ({}, "no 'affordances'"),
        ({"affordances": [], "scale_m": 25.0}, "absurd"),
        ({"affordances": [], "scale_m": 0.0001}, "absurd"),
        ({"affordances": [], "scale_m": "big"}, "number of metres"),
        ({"affordances": [], "mesh": "missing.obj"}, "does not exist"),
        ({"affordances": [], "metric_scale": "no"}, "metric_scale"),
    ],
)
def test_bad_entries_name_the_object(tmp_path, entry, message):
    root = _corpus(tmp_path, {"cube": entry})
    with pytest.raises(ValueError, match=message):
        load_corpus(root)


@pytest.mark.parametrize(
    "text, message",
    [
        ("v 1 2\n", "cube: unreadable mesh"),
        # readable, but no object's mesh (corpus.mesh.mesh_arrays, the check views use)
        ("v 0 0 0\nv 0 0 0\nv 0 0 0\nf 1 2 3\n", "cube: mesh .*zero extent"),
    ],
)
def test_a_bad_mesh_names_the_object(tmp_path, text, message):
    root = _corpus(tmp_path, {"cube": {"affordances": [], "scale_m": 0.1}}, {"cube/mesh.obj": text})
    with pytest.raises(ValueError, match=message):
        load_corpus(root)
    assert len(load_corpus(root, check_meshes=False)) == 1


def test_an_unscaled_mesh_of_absurd_size(tmp_path):
    big = "\n".join(
        line.replace(" 1", " 100") if line.startswith("v ") else line
        for line in CUBE_OBJ.splitlines()
    )
    root = _corpus(tmp_path, {"cube": {"affordances": []}}, {"cube/mesh.obj": big})
    with pytest.raises(ValueError, match="metric_scale"):
        load_corpus(root)


def test_corpus_files(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_corpus(tmp_path / "nope")
    with pytest.raises(FileNotFoundError, match="labels.json"):
        load_corpus(tmp_path)
    (tmp_path / "labels.json").write_text("{not json")
    with pytest.raises(ValueError, match="not valid JSON"):
        load_corpus(tmp_path)
    (tmp_path / "two").mkdir()
    (tmp_path / "two" / "a.obj").write_text(CUBE_OBJ)
    (tmp_path / "two" / "b.obj").write_text(CUBE_OBJ)
    (tmp_path / "labels.json").write_text(json.dumps({"two": {"affordances": []}}))
    with pytest.raises(ValueError, match="expected exactly one"):
        load_corpus(tmp_path)


@pytest.fixture(scope="module")
def shared_corpus():
    if not (SHARED_CORPUS / "labels.json").is_file():
        pytest.skip(f"the shared corpus is not beside this checkout ({SHARED_CORPUS})")
    return load_corpus(SHARED_CORPUS)


def test_the_shared_corpus_of_scanned_meshes(shared_corpus):
    assert len(shared_corpus) == 200
    labels = shared_corpus.labels()
    assert labels[:, AFFORDANCES.index("pick_null")].all()  # every object can be picked
    kit = [o for o in shared_corpus if o.id.startswith("kit_")]
    assert kit and all(not o.metric_scale for o in kit)
    plate = shared_corpus.objects["gso_plate"]
    assert plate.load_mesh().extent.max() == pytest.approx(plate.scale_m)


@pytest.mark.parametrize(
    "entries",
    [
        {"cube": {"affordances": [], "mesh": "../outside/mesh.obj"}},
        {"cube": {"affordances": [], "mesh": "/etc/passwd"}},
        {"..": {"affordances": []}},
        {"../outside": {"affordances": []}},
    ],
)
def test_labels_cannot_name_files_outside_the_corpus(tmp_path, entries):
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "mesh.obj").write_text(CUBE_OBJ)
    root = tmp_path / "corpus"
    root.mkdir()
    _corpus(root, entries)
    with pytest.raises(ValueError, match="leaves the corpus directory"):
        load_corpus(root)
