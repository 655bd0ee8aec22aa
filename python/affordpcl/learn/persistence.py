"""Saving and loading trained JointSVMs in a versioned, pickle-free format.

A model file is one `.npz` archive: the fitted arrays, plus a JSON document
(`metadata`) with the format version, the descriptor version the model was
trained on, and the estimator's parameters. Loading refuses a file whose
format or descriptor version differs from this code's, because its
predictions would silently be wrong. Nothing is ever unpickled.

A model file is input like any other: loading checks sizes before decompressing
(`_files.read_npz`), runs the estimator's own parameter validation, and checks
every array and scalar (shapes consistent with each other, finite, in range,
labels 0/1), so a corrupted or hand-edited file is refused with what is wrong
instead of predicting NaN, looping or answering every affordance.
"""

from __future__ import annotations

import json
import os
from numbers import Integral

import numpy as np

from .._files import read_npz
from ..perception import DESCRIPTOR_VERSION
from .joint_svm import JointSVM

FORMAT = "affordpcl-jointsvm"
#: 2: centred label embedding (label_mean_, candidate_gram_, support_codes_), degree_ and
#: threshold_. 3: solver_, and the approximate solver's landmark expansion (landmarks_,
#: landmark_coef_) in place of the support vectors. Version 2 files are read as "dual".
FORMAT_VERSION = 3
_READABLE_VERSIONS = (2, 3)

#: The arrays every model has, and those of each solver's expansion.
_COMMON_ARRAYS = ("candidates_", "label_mean_", "candidate_gram_", "bias_", "gamma_", "mu_")
_SOLVER_ARRAYS = {
    "dual": ("support_", "dual_coef_", "support_inputs_", "support_codes_"),
    "primal_approx": ("landmarks_", "landmark_coef_"),
}
_SCALARS = ("C_", "n_labels_", "n_features_in_", "threshold_", "degree_")


def save_model(path, model: JointSVM, *, extra: dict | None = None) -> None:
    """Write a fitted JointSVM to `path` (.npz); `extra` is JSON metadata kept with it."""
    if not isinstance(model, JointSVM) or not hasattr(model, "C_"):
        raise ValueError("save_model needs a fitted JointSVM")
    if model.output_kernel is not None:
        raise ValueError(
            "a model with a user-supplied output_kernel cannot be saved (a function is not data)"
        )
    metadata = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "descriptor_version": DESCRIPTOR_VERSION,
        "params": model.get_params(),
        "scalars": {
            **{name: _plain(getattr(model, name)) for name in _SCALARS},
            "solver_": model.solver_,
        },
        "extra": extra or {},
    }
    arrays = {name: getattr(model, name) for name in _arrays_of(model.solver_)}
    with open(os.fspath(path), "wb") as stream:
        np.savez_compressed(stream, metadata=np.array(json.dumps(metadata)), **arrays)


def _arrays_of(solver: str) -> tuple:
    return _COMMON_ARRAYS + _SOLVER_ARRAYS[solver]


def _plain(value):
    return value.item() if hasattr(value, "item") else value


def load_model(path) -> tuple[JointSVM, dict]:
    """Read a model written by `save_model`: (model, extra metadata).

    Raises FileNotFoundError for a missing file and ValueError for a file that is
    not such a model, is corrupt, was written for another format or descriptor
    version, or holds parameters or arrays a fitted JointSVM cannot have.
    """
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"no such model file: '{path}'")
    try:
        arrays = read_npz(
            path,
            required=("metadata", *_COMMON_ARRAYS),
            optional=[name for names in _SOLVER_ARRAYS.values() for name in names],
        )
        metadata = _metadata(arrays.pop("metadata"))
        _check_versions(metadata)
        solver = _solver_of(metadata)
        missing = [name for name in _SOLVER_ARRAYS[solver] if name not in arrays]
        if missing:
            raise ValueError(f"it has no {missing[0]!r} array")
        model = _model_from(metadata, arrays, solver)
    except ValueError as error:
        raise ValueError(f"'{path}' is not a usable affordpcl model: {error}") from None
    return model, metadata["extra"]


def _metadata(text: np.ndarray) -> dict:
    """The JSON document of a model file's 0-d string member."""
    if text.shape != () or text.dtype.kind != "U" or text.dtype.itemsize > 4 << 20:
        raise ValueError("its metadata is not a JSON string of at most 1 MiB")
    try:
        document = json.loads(str(text))
    except (json.JSONDecodeError, RecursionError) as error:
        raise ValueError(f"its metadata is not valid JSON ({error})") from None
    if not isinstance(document, dict):
        raise ValueError("its metadata is not a JSON object")
    return document


def _check_versions(metadata: dict) -> None:
    if metadata.get("format") != FORMAT:
        raise ValueError("it is not an affordpcl JointSVM model")
    if metadata.get("format_version") not in _READABLE_VERSIONS:
        raise ValueError(
            f"it has model format version {metadata.get('format_version')!r}; "
            f"this affordpcl reads versions {', '.join(map(str, _READABLE_VERSIONS))}: "
            "retrain it"
        )
    if metadata.get("descriptor_version") != DESCRIPTOR_VERSION:
        raise ValueError(
            f"it was trained on descriptor version {metadata.get('descriptor_version')!r}; "
            f"this affordpcl computes version {DESCRIPTOR_VERSION}: retrain it"
        )
    for key in ("params", "scalars", "extra"):
        if not isinstance(metadata.get(key), dict):
            raise ValueError(f"its metadata has no {key!r} object")


def _solver_of(metadata: dict) -> str:
    """The solver whose expansion the file holds ("dual" in version 2 files)."""
    if metadata["format_version"] == 2:
        return "dual"
    solver = metadata["scalars"].get("solver_")
    if solver not in _SOLVER_ARRAYS:
        raise ValueError(f"solver_ must be one of {sorted(_SOLVER_ARRAYS)}, got {solver!r}")
    return solver


def _model_from(metadata: dict, arrays: dict, solver: str) -> JointSVM:
    params = metadata["params"]
    known = JointSVM().get_params()
    unknown = sorted(set(params) - set(known))
    if unknown:
        raise ValueError(f"unknown JointSVM parameter {unknown[0]!r}")
    if params.get("output_kernel") is not None:
        raise ValueError("output_kernel must be null in a model file")
    model = JointSVM(**params)
    model._validate_params()  # scikit-learn's own checks: types, ranges, options
    scalars = _checked_scalars(metadata["scalars"])
    checked = _checked_arrays(arrays, scalars, solver)
    for name, value in {**scalars, **checked, "solver_": solver}.items():
        setattr(model, name, value)
    return model


def _checked_scalars(scalars: dict) -> dict:
    missing = [name for name in _SCALARS if name not in scalars]
    if missing:
        raise ValueError(f"its metadata has no scalar {missing[0]!r}")
    for name in ("n_labels_", "n_features_in_"):
        value = scalars[name]
        if isinstance(value, bool) or not isinstance(value, Integral) or not 1 <= value <= 10**6:
            raise ValueError(f"{name} must be an integer in [1, 10^6], got {value!r}")
    for name, low, high in (("C_", 0.0, np.inf), ("threshold_", 0.0, 1.0), ("degree_", 0.0, 1e3)):
        value = scalars[name]
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float))
            or not np.isfinite(value)
            or not low <= value <= high
            or (name in ("C_", "degree_") and value == 0)
        ):
            raise ValueError(f"{name} must be a finite number in [{low}, {high}], got {value!r}")
    return {name: scalars[name] for name in _SCALARS}


def _checked_arrays(arrays: dict, scalars: dict, solver: str) -> dict:
    """The arrays as a fitted JointSVM holds them, after checking shapes, dtypes and values."""
    n_labels, n_features = scalars["n_labels_"], scalars["n_features_in_"]
    n_candidates = len(np.atleast_2d(arrays["candidates_"]))
    shapes = {
        "candidates_": (n_candidates, n_labels),
        "label_mean_": (n_labels,),
        "candidate_gram_": (n_candidates, n_candidates),
        "bias_": (n_labels,),
        "gamma_": (n_labels,),
        "mu_": (n_labels,),
    }
    if solver == "dual":
        n_support = len(np.atleast_1d(arrays["support_"]))
        shapes.update(
            {
                "support_": (n_support,),
                "dual_coef_": (n_support,),
                "support_inputs_": (n_support, n_features),
                "support_codes_": (n_support,),
            }
        )
        inputs = "support_inputs_"
    else:
        n_support = len(np.atleast_2d(arrays["landmarks_"]))
        shapes.update(
            {
                "landmarks_": (n_support, n_features),
                "landmark_coef_": (n_support, n_candidates),
            }
        )
        inputs = "landmarks_"
    checked = {}
    for name, shape in shapes.items():
        array = arrays[name]
        if array.shape != shape:
            raise ValueError(f"{name} has shape {array.shape}, expected {shape}")
        if array.dtype.kind not in "biuf":
            raise ValueError(f"{name} is not numeric (dtype {array.dtype})")
        if not np.isfinite(array).all():
            raise ValueError(f"{name} holds NaN or infinite values")
        checked[name] = array
    if n_support == 0:
        raise ValueError(
            "the model has no support vectors" if solver == "dual" else "the model has no landmarks"
        )
    if solver == "dual":
        for name, upper in (("support_codes_", n_candidates), ("support_", None)):
            values = checked[name]
            if (
                values.dtype.kind not in "iu"
                or values.min() < 0
                or (upper and values.max() >= upper)
            ):
                raise ValueError(f"{name} must hold indices in [0, {upper or 'n'})")
        if (checked["dual_coef_"] < 0).any():
            raise ValueError("dual_coef_ must be >= 0 (the MMR dual's box)")
    if not np.isin(checked["candidates_"], (0, 1)).all():
        raise ValueError("candidates_ must hold only 0 and 1")
    if (checked[inputs] < 0).any():
        raise ValueError(f"{inputs} must be non-negative histograms")
    if (np.abs(checked["label_mean_"]) > 1).any():
        raise ValueError("label_mean_ must lie in [-1, 1] (a mean of signs)")
    checked["candidates_"] = checked["candidates_"].astype(np.int8)
    return checked
