"""Our hill climbing (affordpcl.bayes.search) against pgmpy's HillClimbSearch, and its shortcuts
against the plain computations they replace.

Data: samples of the known networks of tests/bayes_networks.py.
"""

import warnings

import networkx as nx
import numpy as np
import pytest

from affordpcl.bayes import learn_structure
from affordpcl.bayes.local_scores import LikelihoodScore
from affordpcl.bayes.scores import BGe
from affordpcl.bayes.search import hill_climb, reachability
from affordpcl.bayes.structure import clg_forbidden, tier_forbidden
from bayes_networks import (
    DISCRETE_TIERS,
    GAUSS_TIERS,
    clg_sample,
    discrete_sample,
    gaussian_sample,
)

CLG_TIERS = [["object", "action"], ["contact", "height"], ["distance"], ["force"]]


def _pgmpy_climb(frame, scorer, forbidden):
    from pgmpy.causal_discovery import ExpertKnowledge, HillClimbSearch

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        search = HillClimbSearch(
            scoring_method=scorer,
            return_type="dag",
            expert_knowledge=ExpertKnowledge(forbidden_edges=sorted(forbidden) or None),
            show_progress=False,
        )
        return sorted(search.fit(frame).causal_graph_.edges())


def _pgmpy_score(name, frame):
    from pgmpy.structure_score import get_scoring_method

    return get_scoring_method(name, frame)


# (sampler, our score, the scorer pgmpy's search gets, tiers). The old path of learn_structure
# was pgmpy's search with pgmpy's bic-d / bic-g and our BGe; for CLG pgmpy's search gets our
# score, since pgmpy's CG score has another variance convention (local_scores.py).
CASES = {
    "discrete bic, tiers": (lambda: discrete_sample(5000, seed=1), "bic", "bic-d", DISCRETE_TIERS),
    "gaussian bge, tiers": (lambda: gaussian_sample(5000, seed=2), "bge", BGe, GAUSS_TIERS),
    "gaussian bic-g, tiers": (lambda: gaussian_sample(5000, seed=2), "bic-g", "bic-g", GAUSS_TIERS),
    "clg bic-cg, tiers": (
        lambda: clg_sample(5000, seed=1),
        "bic-cg",
        lambda f: LikelihoodScore(f, "bic"),
        CLG_TIERS,
    ),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_one_climb_learns_what_pgmpys_search_learns(case):
    # same edges, same score: these cases have no exactly tied moves, so the fixed tie order
    # (search.py) cannot differ from pgmpy's set order
    make, score, pgmpy_scorer, tiers = CASES[case]
    frame = make()
    ours = learn_structure(frame, score=score, tiers=tiers, restarts=0)
    scorer = pgmpy_scorer(frame) if callable(pgmpy_scorer) else _pgmpy_score(pgmpy_scorer, frame)
    kinds = {c: ours.kinds[c] for c in frame.columns}
    theirs = _pgmpy_climb(frame, scorer, clg_forbidden(kinds) | tier_forbidden(tiers or []))
    assert ours.edges == theirs
    total = sum(scorer.local_score(c, tuple(sorted(p for p, q in theirs if q == c))) for c in frame)
    assert ours.score == pytest.approx(total, rel=1e-9)


def test_where_a_50_variable_climb_stops_pgmpy_finds_no_better_move():
    # 50 Gaussian columns (the 8-node network six times, plus two noise columns). Exactly tied
    # moves (x -> y against y -> x from the empty graph) make the two searches' paths differ
    # here, so the check is that ours ends where pgmpy's move set has nothing left to gain: a
    # wrong legality mask or a stale gain column would stop the climb early. Without a tabu list
    # (which may forbid undoing a recent move where both climbs stop) on both sides.
    from pgmpy.base import DAG
    from pgmpy.causal_discovery import HillClimbSearch

    parts = [gaussian_sample(3000, seed=s).add_suffix(f"_{s}") for s in range(6)]
    frame = parts[0].join(parts[1:])
    frame["noise_a"], frame["noise_b"] = np.random.default_rng(0).normal(size=(2, 3000))
    ours = learn_structure(frame, score="bge", restarts=0, tabu_length=0)
    start = DAG()
    start.add_nodes_from(frame.columns)
    start.add_edges_from(ours.edges)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        search = HillClimbSearch(
            scoring_method=BGe(frame),
            start_dag=start,
            tabu_length=0,
            return_type="dag",
            show_progress=False,
        )
        after = sorted(search.fit(frame).causal_graph_.edges())
    assert after == ours.edges and len(ours.edges) >= 50


@pytest.mark.parametrize("kind", ["gaussian", "bge", "bge with a prior scale"])
def test_additions_at_once_equal_one_at_a_time(kind):
    frame = gaussian_sample(2000, seed=4)
    n = frame.shape[1]
    if kind == "gaussian":
        make = lambda: LikelihoodScore(frame, "bic")  # noqa: E731
    else:
        rng = np.random.default_rng(1)
        half = rng.normal(size=(n, n))
        scale = half @ half.T + n * np.eye(n) if kind.endswith("scale") else None
        make = lambda: BGe(frame, prior_scale=scale)  # noqa: E731
    for child, parents in [(4, frozenset()), (4, frozenset({0, 3})), (7, frozenset({4, 5, 6}))]:
        candidates = [x for x in range(n) if x != child and x not in parents]
        at_once = make().scores_with_one_more(child, parents, candidates)
        single = make()
        one_by_one = [single.score_of(child, parents | {x}) for x in candidates]
        assert at_once == pytest.approx(one_by_one, rel=1e-10)


def test_hill_climbing_respects_acyclicity_forbidden_edges_and_indegree():
    frame = gaussian_sample(3000, seed=1)
    n = frame.shape[1]
    forbidden = np.zeros((n, n), bool)
    forbidden[0, 4] = forbidden[3, 4] = True  # size -> grip and pos -> grip: both true edges
    edges = hill_climb(BGe(frame), n, forbidden, max_indegree=2)
    graph = nx.DiGraph(list(edges))
    assert nx.is_directed_acyclic_graph(graph)
    assert (0, 4) not in edges and (3, 4) not in edges
    assert max(d for _, d in graph.in_degree()) <= 2
    unconstrained = hill_climb(BGe(frame), n, np.zeros((n, n), bool))
    assert max(d for _, d in nx.DiGraph(list(unconstrained)).in_degree()) == 3


def test_reachability_is_the_transitive_closure():
    rng = np.random.default_rng(2)
    adjacency = np.triu(rng.random((12, 12)) < 0.2, k=1)
    order = rng.permutation(12)
    adjacency = adjacency[np.ix_(order, order)]
    graph = nx.DiGraph([tuple(e) for e in np.argwhere(adjacency)])
    graph.add_nodes_from(range(12))
    reach = reachability(adjacency)
    for i in range(12):
        assert set(np.flatnonzero(reach[i])) == nx.descendants(graph, i)


def test_gains_and_reachability_after_moves_equal_a_fresh_computation():
    # the incremental updates (one or two gain columns per move, the closure after an addition)
    # against recomputing everything from the adjacency, over additions, reversals and removals
    from affordpcl.bayes.search import ADD, FLIP, REMOVE, _Climb

    frame = gaussian_sample(1000, seed=5)
    n = frame.shape[1]
    scorer, free = BGe(frame), np.zeros((n, n), bool)
    climb = _Climb(scorer, n, free, [], None)
    moves = [(ADD, 0, 4), (ADD, 4, 6), (ADD, 3, 4), (FLIP, 4, 6), (ADD, 6, 7), (FLIP, 0, 4)]
    moves += [(ADD, 1, 5), (REMOVE, 3, 4), (FLIP, 1, 5), (ADD, 5, 0)]
    for kind, x, y in moves:
        climb.apply(kind, x, y)
        fresh = _Climb(scorer, n, free, list(zip(*np.nonzero(climb.adjacency))), None)
        assert np.array_equal(climb.reach, fresh.reach), (kind, x, y)
        assert np.array_equal(climb.gain, fresh.gain), (kind, x, y)
