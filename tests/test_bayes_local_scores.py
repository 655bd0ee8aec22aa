"""The edge cases of affordpcl.bayes.local_scores that bnlearn's reference data do not reach:
unidentifiable configurations, deterministic relations, unseen declared states, and the CLG
family's limit. Known answers are written out from the definitions in the module docstring."""

import numpy as np
import pandas as pd
import pytest

from affordpcl.bayes.local_scores import LikelihoodScore


def test_a_configuration_too_small_for_its_variance_makes_the_parent_set_impossible():
    rng = np.random.default_rng(0)
    z = rng.normal(size=50)
    group = np.array(["a"] * 48 + ["b"] * 2)  # "b": 2 rows for intercept + slope + variance
    frame = pd.DataFrame({"g": pd.Categorical(group), "z": z, "y": z + rng.normal(size=50)})
    score = LikelihoodScore(frame, "bic")
    assert score.score_of(2, frozenset({0, 1})) == -np.inf
    assert np.isfinite(score.score_of(2, frozenset({0})))  # 2 rows identify a mean and variance
    assert np.isfinite(score.score_of(2, frozenset({1})))


def test_a_deterministic_relation_scores_at_the_variance_floor():
    x = np.random.default_rng(1).normal(size=200)
    frame = pd.DataFrame({"x": x, "y": 3.0 * x + 1.0})
    score = LikelihoodScore(frame, "loglik")
    sd_y = frame["y"].std(ddof=0)
    floor = (1e-6 * sd_y) ** 2  # clg.SD_FLOOR of the column's sd
    expected = -0.5 * 200 * (np.log(2 * np.pi * floor) + 1.0)
    assert score.score_of(1, frozenset({0})) == pytest.approx(expected, rel=1e-9)


def test_declared_states_that_never_occur_do_not_count_as_parameters():
    rng = np.random.default_rng(2)
    a = rng.choice(["p", "q"], size=300)
    b = np.where(rng.random(300) < 0.8, a, "p")
    seen = pd.DataFrame({"a": pd.Categorical(a), "b": pd.Categorical(b)})
    declared = seen.assign(a=pd.Categorical(a, categories=["p", "q", "never"]))
    for penalty in ("bic", "aic"):
        assert LikelihoodScore(declared, penalty).score_of(1, frozenset({0})) == pytest.approx(
            LikelihoodScore(seen, penalty).score_of(1, frozenset({0})), rel=1e-12
        )
    # and the count is q (r - 1) = 2: BIC = loglik - log(300)
    loglik = LikelihoodScore(seen, "loglik").score_of(1, frozenset({0}))
    assert LikelihoodScore(seen, "bic").score_of(1, frozenset({0})) == pytest.approx(
        loglik - np.log(300), rel=1e-12
    )


def test_a_continuous_parent_of_a_discrete_node_is_refused():
    frame = pd.DataFrame({"d": pd.Categorical(["u", "v"] * 10), "x": np.arange(20.0)})
    with pytest.raises(ValueError, match="outside the CLG family"):
        LikelihoodScore(frame, "bic").score_of(0, frozenset({1}))
    with pytest.raises(ValueError, match="penalty"):
        LikelihoodScore(frame, "bdeu")
