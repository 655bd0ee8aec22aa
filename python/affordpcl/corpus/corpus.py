"""Loading and validating an object corpus directory.

A corpus is a directory with `labels.json` mapping object ids to entries
(docs/architecture.md, "Object corpus on disk"): `affordances` (names from
paper 1's Table 1), `mesh` (path relative to the corpus root; when absent, the
single mesh file in the directory named by the id), `scale_m` (longest extent
in metres: the mesh is rescaled to it) and optionally `"metric_scale": false`
(mesh units are not metres: kept at its own size, as the descriptor is
scale-invariant). Other fields are provenance and are kept in
`CorpusObject.info`.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .affordances import AFFORDANCES, encode_affordances
from .mesh import Mesh, mesh_arrays, read_mesh

# A kitchen object between a grain of rice and a table is plausible; outside
# this range a scale is a unit mistake (millimetres, centimetres) or a typo.
MIN_SCALE_M, MAX_SCALE_M = 0.005, 2.0


@dataclass(frozen=True)
class CorpusObject:
    """One labelled object; its mesh is read from `mesh_path` or made by `mesh_factory`.

    `mesh_factory` (a callable returning a Mesh in metres) serves objects that
    live in memory, such as the built-in procedural corpus; it wins over
    `mesh_path`, which is then None or where the object came from.
    """

    id: str
    category: str
    affordances: np.ndarray  # 0/1 over AFFORDANCES
    mesh_path: str | None
    scale_m: float | None
    metric_scale: bool
    info: dict = field(default_factory=dict)
    mesh_factory: Callable[[], Mesh] | None = field(default=None, compare=False, repr=False)

    def load_mesh(self) -> Mesh:
        """The mesh, rescaled so that its longest extent is scale_m when the scale is metric."""
        mesh = self.mesh_factory() if self.mesh_factory is not None else read_mesh(self.mesh_path)
        longest = float(mesh.extent.max())
        if longest <= 0:
            raise ValueError(f"{self.id}: mesh '{self.mesh_path or 'generated'}' has zero extent")
        if self.metric_scale and self.scale_m is not None:
            mesh = mesh.scaled(self.scale_m / longest)
        return mesh


@dataclass(frozen=True)
class Corpus:
    root: str
    objects: dict[str, CorpusObject]

    def __len__(self) -> int:
        return len(self.objects)

    def __iter__(self):
        return iter(self.objects.values())

    def labels(self) -> np.ndarray:
        """(n_objects, 11) 0/1 matrix in the order of `objects`."""
        return np.array([o.affordances for o in self.objects.values()])


def load_corpus(directory, *, check_meshes: bool = True) -> Corpus:
    """Read and validate `directory/labels.json`.

    check_meshes also reads every mesh (clear errors for unreadable ones) and
    compares its size with scale_m. Raises FileNotFoundError for a missing
    directory or labels file, ValueError naming the object for a bad entry.
    """
    root = os.fspath(directory)
    labels_path = os.path.join(root, "labels.json")
    if not os.path.isdir(root):
        raise FileNotFoundError(f"no such corpus directory: '{root}'")
    if not os.path.isfile(labels_path):
        raise FileNotFoundError(f"corpus '{root}' has no labels.json")
    try:
        with open(labels_path, encoding="utf-8") as stream:
            entries = json.load(stream)
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        raise ValueError(f"'{labels_path}' is not valid JSON: {error}") from error
    except RecursionError:  # json's parser recurses once per level of nesting
        raise ValueError(f"'{labels_path}' nests its JSON too deeply to be a labels file") from None
    if not isinstance(entries, dict) or not entries:
        raise ValueError(f"'{labels_path}' must map object ids to entries")
    objects = {}
    for object_id, entry in entries.items():
        obj = _object(root, object_id, entry)
        if check_meshes:
            _check_mesh(obj)
        objects[object_id] = obj
    return Corpus(root, objects)


def _object(root: str, object_id: str, entry) -> CorpusObject:
    if not isinstance(entry, dict):
        raise ValueError(f"{object_id}: entry must be an object, got {type(entry).__name__}")
    if "affordances" not in entry:
        raise ValueError(f"{object_id}: no 'affordances'")
    affordances = encode_affordances(entry["affordances"], owner=object_id)
    metric = entry.get("metric_scale", True)
    if not isinstance(metric, bool):
        raise ValueError(f"{object_id}: metric_scale must be true or false")
    scale = entry.get("scale_m")
    if scale is not None:
        if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not np.isfinite(scale):
            raise ValueError(f"{object_id}: scale_m must be a number of metres, got {scale!r}")
        if metric and not MIN_SCALE_M <= scale <= MAX_SCALE_M:
            raise ValueError(
                f"{object_id}: scale_m = {scale} m is absurd for an object "
                f"(expected {MIN_SCALE_M}-{MAX_SCALE_M} m)"
            )
        if scale <= 0:
            raise ValueError(f"{object_id}: scale_m must be positive, got {scale}")
    info = {
        k: v
        for k, v in entry.items()
        if k not in ("affordances", "mesh", "scale_m", "metric_scale", "category")
    }
    return CorpusObject(
        object_id,
        str(entry.get("category", "")),
        affordances,
        _mesh_path(root, object_id, entry),
        None if scale is None else float(scale),
        metric,
        info,
    )


def _inside_corpus(root: str, path: str, object_id: str, what: str) -> str:
    """`path` if it lies inside the corpus directory (symbolic links resolved): a labels.json
    is data, and must not make the reader open files elsewhere (absolute paths, '..')."""
    base = os.path.realpath(root)
    if os.path.commonpath([base, os.path.realpath(path)]) != base:
        raise ValueError(f"{object_id}: {what} leaves the corpus directory '{root}'")
    return path


def _mesh_path(root: str, object_id: str, entry: dict) -> str:
    if "mesh" in entry:
        path = os.path.normpath(os.path.join(root, str(entry["mesh"])))
        _inside_corpus(root, path, object_id, f"mesh '{entry['mesh']}'")
        if not os.path.isfile(path):
            raise ValueError(f"{object_id}: mesh '{entry['mesh']}' does not exist")
        return path
    directory = _inside_corpus(
        root, os.path.join(root, object_id), object_id, "the object's directory"
    )
    meshes = (
        sorted(f for f in os.listdir(directory) if f.lower().endswith(".obj"))
        if os.path.isdir(directory)
        else []
    )
    if len(meshes) != 1:
        raise ValueError(
            f"{object_id}: no 'mesh' given and '{directory}' holds "
            f"{len(meshes)} .obj files (expected exactly one)"
        )
    return os.path.join(directory, meshes[0])


def _check_mesh(obj: CorpusObject) -> None:
    try:
        mesh = read_mesh(obj.mesh_path)
    except (OSError, ValueError) as error:
        raise ValueError(f"{obj.id}: unreadable mesh: {error}") from error
    try:
        mesh_arrays(mesh)
    except ValueError as error:  # a readable file, but no object's mesh (zero extent, ...)
        raise ValueError(f"{obj.id}: mesh '{obj.mesh_path}': {error}") from error
    longest = float(mesh.extent.max())
    if obj.metric_scale and obj.scale_m is None and not MIN_SCALE_M <= longest <= MAX_SCALE_M:
        raise ValueError(
            f"{obj.id}: mesh extent {longest:.4g} is absurd in metres; give scale_m "
            'or mark the entry "metric_scale": false'
        )


def write_corpus(corpus: Corpus, directory) -> str:
    """Write `corpus` in the on-disk format (labels.json + one OBJ per object) under `directory`.

    Each mesh goes to `<id>/mesh.obj` as `load_mesh` returns it, in metres,
    with every coordinate written exactly (17 significant digits); `scale_m`
    is its longest extent, so `load_corpus(directory)` gives back the same
    objects, labels, info and vertices. The directory is created if missing;
    a labels.json already in it is an error (nothing is overwritten).
    Returns the directory.
    """
    root = os.fspath(directory)
    labels_path = os.path.join(root, "labels.json")
    if os.path.exists(labels_path):
        raise FileExistsError(f"'{labels_path}' exists; write the corpus to an empty directory")
    os.makedirs(root, exist_ok=True)
    entries = {}
    for obj in corpus:
        if not obj.id or os.sep in obj.id or obj.id in (".", ".."):
            raise ValueError(f"object id {obj.id!r} cannot name a directory")
        mesh = obj.load_mesh()
        relative = f"{obj.id}/mesh.obj"
        os.makedirs(os.path.join(root, obj.id), exist_ok=True)
        _write_obj(mesh, os.path.join(root, relative))
        reserved = {"category", "mesh", "affordances", "scale_m", "metric_scale"} & set(obj.info)
        if reserved:
            raise ValueError(f"{obj.id}: info must not hold {sorted(reserved)}")
        entries[obj.id] = {
            "category": obj.category,
            "mesh": relative,
            "affordances": [a for a, on in zip(AFFORDANCES, obj.affordances) if on],
            "scale_m": float(mesh.extent.max()),
            "metric_scale": obj.metric_scale,
            **obj.info,
        }
    with open(labels_path, "w", encoding="utf-8") as stream:
        json.dump(entries, stream, indent=1)
    return root


def _write_obj(mesh: Mesh, path: str) -> None:
    with open(path, "w", encoding="utf-8") as stream:
        stream.write("".join(f"v {x!r} {y!r} {z!r}\n" for x, y, z in mesh.vertices.tolist()))
        stream.write("".join(f"f {a} {b} {c}\n" for a, b, c in (mesh.faces + 1).tolist()))
