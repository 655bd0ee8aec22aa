"""Trained models are saved without pickle, versioned, and refused when versions differ."""

import io
import json
import zipfile

import numpy as np
import pytest

from affordpcl.learn import JointSVM, load_model, save_model


def _fitted(**params):
    rng = np.random.default_rng(0)
    X = rng.dirichlet(np.ones(144), size=40)
    Y = np.zeros((40, 11), dtype=int)
    Y[:20, :3] = 1
    Y[20:, 5:8] = 1
    X[20:, :20] += 0.05
    return JointSVM(**params).fit(X, Y), X


def test_round_trip_gives_the_same_predictions(tmp_path):
    model, X = _fitted(degree=2, nu=0.3, calibration="per_affordance")
    save_model(tmp_path / "m.npz", model, extra={"corpus": "test"})
    loaded, extra = load_model(tmp_path / "m.npz")
    assert extra == {"corpus": "test"}
    assert loaded.get_params() == model.get_params()
    np.testing.assert_array_equal(loaded.predict_confidence(X), model.predict_confidence(X))


def test_the_file_holds_no_pickle(tmp_path):
    model, _ = _fitted()
    save_model(tmp_path / "m.npz", model)
    with zipfile.ZipFile(tmp_path / "m.npz") as archive:
        for name in archive.namelist():
            header = archive.read(name)[:128]
            assert b"'descr': '|O'" not in header, f"{name} is an object (pickled) array"


def _rewrite_metadata(path, change):
    with np.load(path, allow_pickle=False) as archive:
        arrays = {k: np.array(archive[k]) for k in archive.files}
    metadata = json.loads(str(arrays.pop("metadata")))
    change(metadata)
    np.savez(path, metadata=np.array(json.dumps(metadata)), **arrays)


@pytest.mark.parametrize(
    "key, value, message",
    [
        ("format_version", 99, "format version 99"),
        ("descriptor_version", 0, "descriptor version 0"),
        ("format", "other", "not an affordpcl JointSVM"),
    ],
)
def test_other_versions_are_refused(tmp_path, key, value, message):
    model, _ = _fitted()
    path = tmp_path / "m.npz"
    save_model(path, model)
    _rewrite_metadata(path, lambda m: m.__setitem__(key, value))
    with pytest.raises(ValueError, match=message):
        load_model(path)


def test_bad_files(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_model(tmp_path / "none.npz")
    (tmp_path / "junk.npz").write_bytes(b"junk" * 100)
    with pytest.raises(ValueError, match="not a usable"):
        load_model(tmp_path / "junk.npz")
    np.savez(tmp_path / "other.npz", a=np.zeros(3))
    with pytest.raises(ValueError, match="not a usable"):
        load_model(tmp_path / "other.npz")
    with pytest.raises(ValueError, match="fitted"):
        save_model(tmp_path / "m.npz", JointSVM())
    model, _ = _fitted(output_kernel=lambda A, B: A @ B.T / A.shape[1])
    with pytest.raises(ValueError, match="output_kernel"):
        save_model(tmp_path / "m.npz", model)


def _rewrite_arrays(path, change):
    with np.load(path, allow_pickle=False) as archive:
        arrays = {k: np.array(archive[k]) for k in archive.files}
    change(arrays)
    np.savez(path, **arrays)


def _saved(tmp_path):
    model, X = _fitted()
    path = tmp_path / "m.npz"
    save_model(path, model)
    return path, model, X


def _set(name, value):
    return lambda arrays: arrays.__setitem__(name, value(arrays[name]))


@pytest.mark.parametrize(
    "change, message",
    [
        (_set("dual_coef_", lambda a: np.full_like(a, np.nan)), "dual_coef_ holds NaN"),
        (_set("gamma_", lambda a: np.full_like(a, np.inf)), "gamma_ holds NaN or infinite"),
        (_set("candidates_", lambda a: np.full_like(a, 7)), "candidates_ must hold only 0 and 1"),
        (_set("support_inputs_", lambda a: a[:, :-1]), "support_inputs_ has shape"),
        (_set("support_codes_", lambda a: a + 1000), "support_codes_ must hold indices"),
        (_set("dual_coef_", lambda a: -a), "dual_coef_ must be >= 0"),
        (_set("label_mean_", lambda a: a + 3), "label_mean_ must lie in"),
        (_set("mu_", lambda a: a.astype(str)), "mu_ is not numeric"),
        (lambda arrays: arrays.pop("bias_"), "no 'bias_' array"),
    ],
)
def test_arrays_a_fitted_model_cannot_have_are_refused(tmp_path, change, message):
    path, _, _ = _saved(tmp_path)
    _rewrite_arrays(path, change)
    with pytest.raises(ValueError, match=message):
        load_model(path)


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda m: m["params"].__setitem__("degree", 0), "degree"),
        (lambda m: m["params"].__setitem__("degree", -3), "degree"),
        (lambda m: m["params"].__setitem__("sigma", 0), "sigma"),
        (lambda m: m["params"].__setitem__("confidence_mode", "other"), "confidence_mode"),
        (lambda m: m["params"].__setitem__("flavour", 1), "unknown JointSVM parameter 'flavour'"),
        (lambda m: m.pop("params"), "no 'params' object"),
        (lambda m: m.__setitem__("params", [1, 2]), "no 'params' object"),
        (lambda m: m.pop("scalars"), "no 'scalars' object"),
        (lambda m: m["scalars"].pop("threshold_"), "no scalar 'threshold_'"),
        (lambda m: m["scalars"].__setitem__("n_labels_", 10**12), "n_labels_ must be an integer"),
        (lambda m: m["scalars"].__setitem__("degree_", -1.0), "degree_ must be"),
        (lambda m: m["scalars"].__setitem__("C_", float("nan")), "C_ must be"),
    ],
)
def test_metadata_a_fitted_model_cannot_have_is_refused(tmp_path, change, message):
    """Each of these once looped forever (degree <= 0), crashed with a KeyError or
    AttributeError, or gave confidences of exactly 1 (sigma 0)."""
    path, _, _ = _saved(tmp_path)
    _rewrite_metadata(path, change)
    with pytest.raises(ValueError, match=message):
        load_model(path)


def test_metadata_that_is_not_an_object_is_refused(tmp_path):
    path, _, _ = _saved(tmp_path)
    _rewrite_arrays(path, lambda a: a.__setitem__("metadata", np.array("[1, 2, 3]")))
    with pytest.raises(ValueError, match="not a JSON object"):
        load_model(path)


def test_a_header_that_claims_more_than_its_data_is_refused_before_reading(tmp_path):
    """A .npy member whose header says (10^12,) float64 but holds a few bytes: refused from
    the header and the member's size, without allocating 8 TB."""
    path, _, _ = _saved(tmp_path)
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        header, {"descr": "<f8", "fortran_order": False, "shape": (10**12,)}
    )
    bad = tmp_path / "bad.npz"
    with zipfile.ZipFile(path) as source, zipfile.ZipFile(bad, "w") as target:
        for info in source.infolist():
            if info.filename != "gamma_.npy":
                target.writestr(info.filename, source.read(info.filename))
        target.writestr("gamma_.npy", header.getvalue() + b"\0" * 64)
    with pytest.raises(ValueError, match="declares an array of shape"):
        load_model(bad)


def test_archives_that_inflate_far_beyond_their_size_are_refused(tmp_path, monkeypatch):
    """A zip bomb (a few MB that inflate to many GB) is refused from the members' declared
    sizes before anything is inflated; shown with the allowance lowered below a real model."""
    from affordpcl import _files

    path, _, _ = _saved(tmp_path)
    monkeypatch.setattr(_files, "NPZ_SMALL_BYTES", 0)
    monkeypatch.setattr(_files, "NPZ_MAX_RATIO", 0.5)
    with pytest.raises(ValueError, match="zip bomb"):
        load_model(path)


def test_truncated_archive_is_refused(tmp_path):
    path, _, _ = _saved(tmp_path)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match="not a usable"):
        load_model(path)


def test_loaded_model_keeps_its_threshold_and_degree(tmp_path):
    path, model, X = _saved(tmp_path)
    loaded, _ = load_model(path)
    assert loaded.threshold_ == model.threshold_ and loaded.degree_ == model.degree_
    np.testing.assert_array_equal(loaded.predict(X), model.predict(X))
