"""BGe (affordpcl.bayes.scores) against independent derivations and its defining properties.

Data: Gaussian samples drawn in numpy from networks with known structure
(tests/bayes_networks.py), never from the robot harness.
"""

import numpy as np
import pandas as pd
import pytest
from scipy.stats import multivariate_t

from affordpcl.bayes import BGe, structure_score
from bayes_networks import GAUSS_EDGES, gaussian_sample


def _sequential_log_marginal(x, nu, alpha_mu, alpha_w, t):
    """log p(D) as the product of posterior-predictive Student-t densities (chain rule).

    Normal-Wishart updates, one row at a time; an independent route to the closed form.
    """
    _n_rows, n_vars = x.shape
    tmat, mean, a_mu, a_w = t * np.eye(n_vars), nu.astype(float).copy(), alpha_mu, alpha_w
    total = 0.0
    for row in x:
        dof = a_w - n_vars + 1
        shape = tmat * (a_mu + 1) / (a_mu * dof)
        total += multivariate_t(loc=mean, shape=shape, df=dof).logpdf(row)
        diff = (row - mean)[:, None]
        tmat = tmat + (a_mu / (a_mu + 1)) * (diff @ diff.T)
        mean = (a_mu * mean + row) / (a_mu + 1)
        a_mu, a_w = a_mu + 1, a_w + 1
    return total


def test_bge_closed_form_matches_sequential_predictive():
    frame = gaussian_sample(40, seed=3)[["size", "pos", "grip", "slip"]]
    score = BGe(frame)
    n = frame.shape[1]
    for subset in (["grip"], ["size", "grip"], ["pos", "grip", "slip"], list(frame.columns)):
        idx = [list(frame.columns).index(c) for c in subset]
        # the marginal prior on a subset Y has alpha_w - n + |Y| degrees of freedom and T_YY
        expected = _sequential_log_marginal(
            score.x_[:, idx],
            score.nu[idx],
            score.alpha_mu,
            score.alpha_w - n + len(subset),
            score.t_,
        )
        assert score.log_marginal(subset) == pytest.approx(expected, rel=1e-9, abs=1e-7)


def test_bge_is_score_equivalent():
    frame = gaussian_sample(2000, seed=1)[["size", "pos", "grip"]]
    chain = structure_score(frame, [("size", "grip"), ("grip", "pos")], "bge")
    reverse_chain = structure_score(frame, [("pos", "grip"), ("grip", "size")], "bge")
    fork = structure_score(frame, [("grip", "size"), ("grip", "pos")], "bge")
    collider = structure_score(frame, [("size", "grip"), ("pos", "grip")], "bge")
    assert chain == pytest.approx(reverse_chain, abs=1e-6)
    assert chain == pytest.approx(fork, abs=1e-6)
    # grip <- size, pos is the truth (a v-structure): not equivalent to the chain, and better
    assert collider > chain + 10


def test_bge_penalises_an_independent_extra_parent():
    rng = np.random.default_rng(5)
    for n_rows in (1000, 10000):
        frame = pd.DataFrame({"a": rng.normal(size=n_rows), "b": rng.normal(size=n_rows)})
        score = BGe(frame)
        delta = score.local_score("b", ("a",)) - score.local_score("b", ())
        # one extra regression coefficient costs about (log N) / 2
        assert -0.5 * np.log(n_rows) - 3.0 < delta < -0.5 * np.log(n_rows) + 2.0


def test_bge_ranks_the_true_dag_first():
    frame = gaussian_sample(3000, seed=2)
    truth = structure_score(frame, GAUSS_EDGES, "bge")
    for k in range(len(GAUSS_EDGES)):
        dropped = GAUSS_EDGES[:k] + GAUSS_EDGES[k + 1 :]
        assert structure_score(frame, dropped, "bge") < truth
    assert structure_score(frame, GAUSS_EDGES + [("hue", "lift")], "bge") < truth


def test_bge_rejects_bad_input():
    with pytest.raises(ValueError, match="constant"):
        BGe(pd.DataFrame({"a": [1.0, 2.0, 3.0], "b": [1.0, 1.0, 1.0]}))
    with pytest.raises(ValueError, match="alpha_w"):
        BGe(pd.DataFrame({"a": [1.0, 2.0, 3.0], "b": [1.0, 0.0, 2.0]}), alpha_w=2.0)


def test_a_graph_scores_the_marginals_of_its_families():
    """log p(D | G) = sum over nodes of log p(D_family) - log p(D_parents), with p of the empty
    set 1: the empty graph scores the product of the single marginals, and one edge replaces
    two of them by their pair's. (A constant added for roots would shift graphs by their
    number of roots, which equivalence tests cannot see.)"""
    frame = gaussian_sample(200, seed=2)[["size", "pos", "grip"]]
    score = BGe(frame)
    single = {c: score.log_marginal([c]) for c in frame.columns}
    assert structure_score(frame, [], "bge") == pytest.approx(sum(single.values()), rel=1e-12)
    assert score.local_score("grip", ()) == pytest.approx(single["grip"], rel=1e-12)
    one_edge = structure_score(frame, [("size", "grip")], "bge")
    assert one_edge == pytest.approx(
        score.log_marginal(["size", "grip"]) + single["pos"], rel=1e-12
    )
