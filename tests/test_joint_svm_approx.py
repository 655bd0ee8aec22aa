"""The approximate JointSVM solver (Nystroem landmarks, the one-class problem in the primal;
docs/algorithms.md section 8.11) converges to the exact dual as landmarks are added, is
deterministic for a seed, is chosen above a size, and survives a model file."""

import json

import numpy as np
import pytest

from affordpcl.learn import JointSVM, joint_svm, load_model, save_model
from test_joint_svm_scale import _views

# A fixed threshold skips the five held-out fits where they are not what is tested.
FAST = {"threshold": 0.5}
# Both solvers run to a tight tolerance where their solutions are compared: at the default
# 1e-3 the primal's L-BFGS stops ~1 % away (docs/algorithms.md section 8.11).
TIGHT = {"tol": 1e-5}


@pytest.fixture(scope="module")
def data():
    X, Y, _ = _views(600, seed=1)  # the last 200: held-out views of the same families
    return X[:400], Y[:400], X[400:]


@pytest.fixture(scope="module")
def exact(data):
    X, Y, X_test = data
    model = JointSVM(solver="dual", **FAST, **TIGHT).fit(X, Y)
    return model, model.decision_function(X_test)


def _relative_error(model, X_test, reference):
    return np.abs(model.decision_function(X_test) - reference).max() / np.abs(reference).max()


def test_converges_to_the_exact_dual_as_landmarks_grow(data, exact):
    X, Y, X_test = data
    exact_model, reference = exact
    errors = {}
    for m in (40, 400):
        model = JointSVM(solver="primal_approx", n_components=m, **FAST, **TIGHT).fit(X, Y)
        errors[m] = _relative_error(model, X_test, reference)
        if m == 400:  # every row a landmark: the kernel is exact, only the smoothing remains
            assert model.C_ == pytest.approx(exact_model.C_, rel=0.01)
            np.testing.assert_array_equal(
                model.predict_inferred(X_test), exact_model.predict_inferred(X_test)
            )
    assert errors[400] < 0.01, errors
    assert errors[400] < errors[40] / 5, errors


def test_a_user_output_kernel_converges_too(data):
    X, Y, X_test = data

    def output(S1, S2):  # a PSD kernel on sign vectors, not the linear one
        return np.exp(-0.5 * ((S1[:, None, :] - S2[None, :, :]) ** 2).mean(axis=2))

    dual = JointSVM(solver="dual", output_kernel=output, **FAST, **TIGHT).fit(X, Y)
    approx = JointSVM(
        solver="primal_approx", n_components=len(X), output_kernel=output, **FAST, **TIGHT
    )
    approx.fit(X, Y)
    assert _relative_error(approx, X_test, dual.decision_function(X_test)) < 0.01
    np.testing.assert_array_equal(approx.predict_inferred(X_test), dual.predict_inferred(X_test))


def test_deterministic_for_a_seed(data):
    X, Y, X_test = data
    fits = [
        JointSVM(solver="primal_approx", n_components=60, random_state=s, **FAST).fit(X, Y)
        for s in (3, 3, 4)
    ]
    np.testing.assert_array_equal(fits[0].landmarks_, fits[1].landmarks_)
    np.testing.assert_array_equal(
        fits[0].decision_function(X_test), fits[1].decision_function(X_test)
    )
    assert not np.array_equal(fits[0].landmarks_, fits[2].landmarks_)


def test_auto_chooses_the_primal_above_the_size(data, monkeypatch):
    X, Y, _ = data
    assert JointSVM(**FAST).fit(X, Y).solver_ == "dual"
    monkeypatch.setattr(joint_svm, "APPROX_ABOVE", len(X) - 1)
    model = JointSVM(n_components=50, **FAST).fit(X, Y)
    assert model.solver_ == "primal_approx"
    assert model.landmarks_.shape == (50, X.shape[1])


def test_held_out_fits_choose_a_threshold_close_to_the_exact_ones(data):
    """threshold='roc' and out-of-fold calibration run the held-out fits, which the primal
    route warm-starts from the whole fit's solution."""
    X, Y, X_test = data
    kwargs = {"calibration_source": "out_of_fold", "threshold": "roc", **TIGHT}
    dual = JointSVM(solver="dual", **kwargs).fit(X, Y)
    approx = JointSVM(solver="primal_approx", n_components=len(X), **kwargs).fit(X, Y)
    assert approx.threshold_ == pytest.approx(dual.threshold_, abs=0.01)
    np.testing.assert_allclose(
        approx.predict_confidence(X_test), dual.predict_confidence(X_test), atol=0.01
    )


def test_model_file_round_trip(data, tmp_path):
    X, Y, X_test = data
    model = JointSVM(solver="primal_approx", n_components=50, **FAST).fit(X, Y)
    save_model(tmp_path / "m.npz", model)
    loaded, _ = load_model(tmp_path / "m.npz")
    assert loaded.solver_ == "primal_approx"
    assert loaded.get_params() == model.get_params()
    np.testing.assert_array_equal(
        loaded.predict_confidence(X_test), model.predict_confidence(X_test)
    )


def _rewrite(path, change):
    with np.load(path, allow_pickle=False) as archive:
        arrays = {k: np.array(archive[k]) for k in archive.files}
    change(arrays)
    np.savez(path, **arrays)


def test_a_format_2_file_is_read_as_the_dual(data, tmp_path):
    """Files written before the primal solver (format 2: no solver_, no new parameters)."""
    X, Y, X_test = data
    model = JointSVM(solver="dual", **FAST).fit(X, Y)
    path = tmp_path / "m.npz"
    save_model(path, model)

    def as_version_2(arrays):
        metadata = json.loads(str(arrays["metadata"]))
        metadata["format_version"] = 2
        del metadata["scalars"]["solver_"]
        for name in ("solver", "n_components", "random_state"):
            del metadata["params"][name]
        arrays["metadata"] = np.array(json.dumps(metadata))

    _rewrite(path, as_version_2)
    loaded, _ = load_model(path)
    assert loaded.solver_ == "dual"
    np.testing.assert_array_equal(
        loaded.predict_confidence(X_test), model.predict_confidence(X_test)
    )


def test_a_broken_landmark_file_is_refused(data, tmp_path):
    X, Y, _ = data
    path = tmp_path / "m.npz"
    save_model(path, JointSVM(solver="primal_approx", n_components=50, **FAST).fit(X, Y))
    _rewrite(path, lambda a: a.__setitem__("landmark_coef_", a["landmark_coef_"][:, :-1]))
    with pytest.raises(ValueError, match="landmark_coef_ has shape"):
        load_model(path)
