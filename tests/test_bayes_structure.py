"""Structure recovery (affordpcl.bayes.structure) on data sampled from known networks.

All data here come from the ground-truth networks of tests/bayes_networks.py
(pgmpy sampling for the discrete one, numpy for the Gaussian and CLG ones).
"""

import pytest

from affordpcl.bayes import learn_structure, parse_tiers, shd
from affordpcl.bayes.structure import cpdag_edges, default_tiers
from bayes_networks import (
    CLG_CONTINUOUS,
    CLG_DISCRETE,
    CLG_EDGES,
    DISCRETE_CARD,
    DISCRETE_EDGES,
    DISCRETE_TIERS,
    GAUSS_EDGES,
    GAUSS_TIERS,
    clg_sample,
    discrete_sample,
    gaussian_sample,
)


@pytest.fixture(scope="module")
def discrete():
    return discrete_sample(5000, seed=1)


def test_shd_counts_missing_extra_and_reversed_edges():
    truth = [("a", "b"), ("b", "c")]
    assert shd(truth, truth) == 0
    assert shd(truth, [("a", "b")]) == 1
    assert shd(truth, [("a", "b"), ("c", "b")]) == 1
    assert shd(truth, [("a", "b"), ("b", "c"), ("a", "c")]) == 1
    assert shd(truth, []) == 2


def test_discrete_hill_climbing_with_tiers_recovers_the_network(discrete):
    learned = learn_structure(discrete, score="bic", method="hc", tiers=DISCRETE_TIERS)
    assert shd(DISCRETE_EDGES, learned.edges) <= 1
    assert learned.score_name == "bic" and learned.nodes == list(DISCRETE_CARD)


def test_random_restarts_escape_a_local_optimum():
    # AIC without tiers on the network drawn with seed 3, N = 5000, data seed 3: one greedy
    # climb stops at SHD 9 (score -28565.5); the seeded restarts reach SHD 3 (-28525.0).
    # (The case this test used before, BIC with tiers at N = 10k, is solved by one climb since
    # ties between equally scored moves go to a fixed order; benchmarks/README.md.)
    frame = discrete_sample(5000, seed=3, network_seed=3)
    greedy = learn_structure(frame, score="aic", restarts=0)
    restarted = learn_structure(frame, score="aic", restarts=10, seed=0)
    assert shd(DISCRETE_EDGES, greedy.edges) == 9 and shd(DISCRETE_EDGES, restarted.edges) == 3
    assert restarted.score > greedy.score + 30


def test_discrete_ges_recovers_the_equivalence_class(discrete):
    learned = learn_structure(discrete, score="bic", method="ges")
    truth = cpdag_edges(DISCRETE_EDGES, list(DISCRETE_CARD))
    found = cpdag_edges(learned.edges, list(DISCRETE_CARD))
    assert len(truth[0] ^ found[0]) + len(truth[1] ^ found[1]) <= 1


def test_aic_is_at_least_as_dense_as_bic(discrete):
    # theory (docs/algorithms.md section 13.3): the AIC penalty is smaller for N > e^2,
    # whatever P2 says
    bic = learn_structure(discrete, score="bic", tiers=DISCRETE_TIERS, restarts=0)
    aic = learn_structure(discrete, score="aic", tiers=DISCRETE_TIERS, restarts=0)
    assert len(aic.edges) >= len(bic.edges)
    assert shd(DISCRETE_EDGES, aic.edges) <= 3


def test_gaussian_ges_with_bge_recovers_the_network():
    frame = gaussian_sample(5000, seed=1, network_seed=1)
    learned = learn_structure(frame, score="bge", method="ges")
    assert shd(GAUSS_EDGES, learned.edges) <= 1


@pytest.mark.parametrize("score", ["bge", "bic-g"])
def test_gaussian_tiered_hill_climbing_recovers_the_network(score):
    frame = gaussian_sample(5000, seed=2)
    learned = learn_structure(frame, score=score, tiers=GAUSS_TIERS, restarts=0)
    assert shd(GAUSS_EDGES, learned.edges) <= 1


def test_gaussian_scores_survive_column_names_that_are_not_identifiers():
    frame = gaussian_sample(2000, seed=1).rename(columns={"size": "obj size", "grip": "grip-dist"})
    learned = learn_structure(
        frame,
        score="bic-g",
        restarts=0,
        tiers=[["obj size", "ecc", "hue", "pos"], ["grip-dist", "slip"], ["force"], ["lift"]],
    )
    assert ("obj size", "grip-dist") in learned.edges


@pytest.mark.parametrize("score", ["bic-cg", "aic-cg"])
def test_clg_learning_forbids_continuous_to_discrete_edges(score):
    frame = clg_sample(5000, seed=1)
    kinds = {
        **dict.fromkeys(CLG_DISCRETE, "discrete"),
        **dict.fromkeys(CLG_CONTINUOUS, "continuous"),
    }
    searches = [learn_structure(frame, score=score, method="hc", restarts=0)]
    if (
        score == "bic-cg"
    ):  # GES takes constraints through ConstrainedScore; slower, so on fewer rows
        searches.append(learn_structure(frame.iloc[:1500], score=score, method="ges"))
    for free in searches:
        assert not [
            e for e in free.edges if kinds[e[0]] == "continuous" and kinds[e[1]] == "discrete"
        ]
    tiered = learn_structure(
        frame,
        score=score,
        restarts=0,
        tiers=[["object", "action"], ["contact", "height"], ["distance"], ["force"]],
    )
    assert shd(CLG_EDGES, tiered.edges) <= 1


def test_default_tiers_of_an_interaction_log():
    tiers, forbidden = default_tiers(
        ["colour", "shape", "action", "action_speed", "force", "distance"]
    )
    assert tiers == [["colour", "shape", "action", "action_speed"], ["force", "distance"]]
    assert ("colour", "action") in forbidden and ("action_speed", "shape") in forbidden
    assert default_tiers(["a", "b"]) == ([], set())


def test_bad_arguments_are_clear_errors(discrete):
    with pytest.raises(ValueError, match="unknown score"):
        learn_structure(discrete, score="BIC")
    with pytest.raises(ValueError, match="unknown method"):
        learn_structure(discrete, method="pc")
    with pytest.raises(ValueError, match="needs continuous"):
        learn_structure(discrete, score="bge")
    with pytest.raises(ValueError, match="unknown column"):
        learn_structure(discrete, tiers=[["colour"], ["nope"]])
    with pytest.raises(ValueError, match="empty tier"):
        parse_tiers("a, b > ")
    assert parse_tiers("a,b > c") == [["a", "b"], ["c"]]
