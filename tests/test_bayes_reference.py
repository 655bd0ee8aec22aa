"""Our network scores against bnlearn 4.9, an independent implementation, per node.

Data and scores: ../shared/data/reference (bnlearn's data sets and `score(..., by.node = TRUE)`
for each DAG; see its README). The tests skip when that directory is absent.

Conventions: every score but the Gaussian log-likelihood is bnlearn's. bnlearn evaluates a
continuous node's density with the unbiased residual variance RSS / (N_j - p) (p regression
coefficients, per configuration j of the discrete parents); ours is the maximum-likelihood
RSS / N_j (the maximised likelihood BIC and AIC are defined with; local_scores' docstring).
:func:`_bnlearn_variance_term` converts; it is exact (to 1e-11 on every node here).
"""

import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from affordpcl.bayes import learn_structure, structure_score
from affordpcl.bayes.local_scores import LikelihoodScore
from affordpcl.bayes.scores import BGe
from affordpcl.bayes.search import hill_climb
from affordpcl.bayes.table import column_kinds, prepare

REFERENCE = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "reference"
pytestmark = pytest.mark.skipif(
    not (REFERENCE / "scores.txt").is_file(),
    reason=f"bnlearn's reference scores are not beside this checkout ({REFERENCE})",
)

# bnlearn's true DAGs of its data sets (its documentation). The "wrong chain" DAGs are not
# spelled out in the README; these are the parent sets whose scores reproduce every node of
# its lines (the CLG chain keeps continuous -> discrete edges out).
DAGS = {
    "gaussian_test": {
        "true": "[A][B][E][G][C|A:B][D|B][F|A:D:E:G]",
        "wrong": "[A][B|A][C|B][D|C][E|D][F|E][G|F]",
    },
    "learning_test": {
        "true": "[A][C][F][B|A][D|A:C][E|B:F]",
        "wrong": "[A][B|A][C|B][D|C][E|D][F|E]",
    },
    "clgaussian_test": {
        "true": "[A][B][C][H][D|A:H][F|B:C][E|B:D][G|A:D:E:F]",
        "wrong": "[A][B][C][F][H][D|A][E|B][G|A:D]",
    },
}
# bnlearn score name -> (our penalty, our name in learn_structure's SCORES or None)
FAMILIES = {
    "gaussian_test": {
        "loglik-g": ("loglik", None),
        "bic-g": ("bic", "bic-g"),
        "aic-g": ("aic", None),
    },
    "learning_test": {"loglik": ("loglik", None), "bic": ("bic", "bic"), "aic": ("aic", "aic")},
    "clgaussian_test": {
        "loglik-cg": ("loglik", None),
        "bic-cg": ("bic", "bic-cg"),
        "aic-cg": ("aic", "aic-cg"),
    },
}


def _parse_model_string(text: str) -> dict:
    """bnlearn's ``[C|A:B]`` notation -> {node: tuple of parents}."""
    out = {}
    for item in re.findall(r"\[([^\]]+)\]", text):
        node, _, parents = item.partition("|")
        out[node] = tuple(parents.split(":")) if parents else ()
    return out


def _reference() -> dict:
    """key (data set|DAG|score[|arguments]) -> {node: score}."""
    out = {}
    for line in (REFERENCE / "scores.txt").read_text().splitlines():
        key, total, nodes = line.split("\t")
        per_node = {k: float(v) for k, v in (item.split("=") for item in nodes.split(","))}
        assert sum(per_node.values()) == pytest.approx(float(total), rel=1e-12)
        out[key] = per_node
    return out


@pytest.fixture(scope="module")
def reference():
    return _reference()


@pytest.fixture(scope="module")
def frames():
    out = {}
    for name in DAGS:
        raw = pd.read_csv(REFERENCE / f"{name}.csv")
        out[name] = prepare(raw, column_kinds(raw))
    return out


def _parents(name, dag, columns) -> dict:
    if dag == "empty":
        return dict.fromkeys(columns, ())
    return _parse_model_string(DAGS[name][dag])


def _bnlearn_variance_term(frame, node, parents) -> float:
    """bnlearn's Gaussian log-likelihood minus ours for a continuous node (module docstring)."""
    discrete = [p for p in parents if isinstance(frame[p].dtype, pd.CategoricalDtype)]
    p = 1 + len(parents) - len(discrete)
    sizes = (
        frame.groupby(discrete, observed=True).size().to_numpy(float)
        if discrete
        else np.array([len(frame)], float)
    )
    return float(np.sum(-0.5 * sizes * np.log(sizes / (sizes - p)) + 0.5 * p))


def _ours_in_bnlearn_convention(frame, scorer, node, parents) -> float:
    index = {c: k for k, c in enumerate(frame.columns)}
    value = scorer.score_of(index[node], frozenset(index[p] for p in parents))
    if not isinstance(frame[node].dtype, pd.CategoricalDtype):
        value += _bnlearn_variance_term(frame, node, parents)
    return value


CASES = [
    (name, dag, score)
    for name, family in FAMILIES.items()
    for dag in ("true", "empty", "wrong")
    for score in family
]


@pytest.mark.parametrize("name, dag, score", CASES)
def test_likelihood_scores_match_bnlearn_per_node(frames, reference, name, dag, score):
    frame = frames[name]
    scorer = LikelihoodScore(frame, penalty=FAMILIES[name][score][0])
    expected = reference[f"{name}|{dag}|{score}"]
    parents = _parents(name, dag, frame.columns)
    assert set(expected) == set(frame.columns)
    for node in frame.columns:
        ours = _ours_in_bnlearn_convention(frame, scorer, node, parents[node])
        assert ours == pytest.approx(expected[node], rel=1e-9), (node, parents[node])


@pytest.mark.parametrize(
    "name, score",
    [(n, s) for n, family in FAMILIES.items() for s, (_, ours) in family.items() if ours],
)
def test_named_scores_of_learn_structure_total_bnlearns(frames, reference, name, score):
    # through the public API: the name -> implementation mapping is checked too
    frame = frames[name]
    ours_name = FAMILIES[name][score][1]
    for dag in ("true", "wrong"):
        parents = _parents(name, dag, frame.columns)
        edges = [(p, c) for c, ps in parents.items() for p in ps]
        total = structure_score(frame, edges, ours_name)
        converted = total + sum(
            _bnlearn_variance_term(frame, c, parents[c])
            for c in frame.columns
            if not isinstance(frame[c].dtype, pd.CategoricalDtype)
        )
        assert converted == pytest.approx(
            sum(reference[f"{name}|{dag}|{score}"].values()), rel=1e-9
        )


BGE_LINES = {  # key suffix -> BGe arguments on the data as given
    "bge": {},
    "bge|iss.mu=10;iss.w=12": {"alpha_mu": 10, "alpha_w": 12},
    "bge|iss.mu=1;iss.w=9;nu=0,0,0,0,0,0,0": {"alpha_mu": 1, "alpha_w": 9, "nu": np.zeros(7)},
    "bge|iss.mu=5;iss.w=20;nu=1,2,3,4,5,6,7": {
        "alpha_mu": 5,
        "alpha_w": 20,
        "nu": np.arange(1.0, 8.0),
    },
}


@pytest.mark.parametrize("line", sorted(BGE_LINES))
def test_bge_matches_bnlearn_per_node(frames, reference, line):
    frame = frames["gaussian_test"]
    # bnlearn scores the data as given; ours standardises by default (scores.py), so off here
    score = BGe(frame, standardize=False, **BGE_LINES[line])
    dags = ("true", "empty", "wrong") if line == "bge" else ("true",)
    for dag in dags:
        parents = _parents("gaussian_test", dag, frame.columns)
        expected = reference[f"gaussian_test|{dag}|{line}"]
        for node in frame.columns:
            ours = score.local_score(node, parents[node])
            assert ours == pytest.approx(expected[node], rel=1e-10), (dag, node)


def test_the_prior_mean_moves_bge_as_bnlearn_says(frames, reference):
    # the three non-default lines differ from the default by tens to hundreds per node: a
    # prior-mean term dropped or given the wrong sign would not match them
    default = reference["gaussian_test|true|bge"]
    shifted = reference["gaussian_test|true|bge|iss.mu=5;iss.w=20;nu=1,2,3,4,5,6,7"]
    assert max(abs(default[n] - shifted[n]) for n in default) > 500


def test_bge_under_rescaling_changes_by_the_log_jacobian(frames):
    # x' = d x + c per column; with nu' = d nu + c (here: the sample means) and T' = D T D,
    # R' = D R D, so log p(D'_Y) = log p(D_Y) - N sum_{i in Y} log d_i and the local score
    # of X changes by -N log d_X (scores.py)
    frame = frames["gaussian_test"]
    d = np.array([0.001, 2.0, 50.0, 1.0, 7.5, 0.2, 1000.0])
    c = np.array([3.0, -40.0, 0.0, 1e4, 2.0, -7.0, 0.5])
    scaled = frame * d + c
    base = BGe(frame, standardize=False, alpha_mu=3.0, alpha_w=12.0)
    moved = BGe(
        scaled, standardize=False, alpha_mu=3.0, alpha_w=12.0, prior_scale=base.T_ * np.outer(d, d)
    )
    parents = _parents("gaussian_test", "true", frame.columns)
    for k, node in enumerate(frame.columns):
        expected = base.local_score(node, parents[node]) - len(frame) * np.log(d[k])
        assert moved.local_score(node, parents[node]) == pytest.approx(expected, rel=1e-9)
    # without transforming T the score is not invariant (T = t I is not scale-free), which is
    # why learn_structure standardises: then rescaling changes nothing at all
    plain = BGe(scaled, standardize=False, alpha_mu=3.0, alpha_w=12.0)
    assert abs(plain.local_score("G", ()) - moved.local_score("G", ())) > 1.0
    standard, standard_scaled = BGe(frame), BGe(scaled)
    for node in frame.columns:
        assert standard_scaled.local_score(node, parents[node]) == pytest.approx(
            standard.local_score(node, parents[node]), rel=1e-10
        )


def _learned_by_bnlearn() -> dict:
    out = {}
    for line in (REFERENCE / "hc_learned.txt").read_text().splitlines():
        key, model = line.split("\t")
        out[key] = {(p, c) for c, ps in _parse_model_string(model).items() for p in ps}
    return out


@pytest.mark.parametrize(
    "name, ours, key",
    [
        ("learning_test", "bic", "learning_test_bic"),
        ("gaussian_test", "bic-g", "gaussian_test_bicg"),
        ("clgaussian_test", "bic-cg", "clgaussian_test_biccg"),
    ],
)
def test_hill_climbing_learns_what_bnlearn_learns(frames, name, ours, key):
    # bnlearn's hc: from the empty graph, one climb, no restarts, no tabu list (pgmpy's default
    # tabu list forbids undoing any of the last 100 moves, so on gaussian_test C -> F, added
    # early, is never removed: a worse optimum by 2.6). Its scores differ from ours
    # only by the variance convention, which does not change which move is best here
    learned = learn_structure(frames[name], score=ours, restarts=0, tabu_length=0)
    assert set(learned.edges) == _learned_by_bnlearn()[key]


def test_hill_climbing_with_bnlearns_bge_learns_what_bnlearn_learns(frames):
    frame = frames["gaussian_test"]
    scorer = BGe(frame, standardize=False)  # bnlearn's defaults
    forbidden = np.zeros((frame.shape[1], frame.shape[1]), bool)
    edges = hill_climb(scorer, frame.shape[1], forbidden, tabu_length=0)
    named = {(frame.columns[u], frame.columns[v]) for u, v in edges}
    assert named == _learned_by_bnlearn()["gaussian_test_bge"]


def test_with_pgmpys_tabu_list_the_climb_ends_where_pgmpys_does(frames):
    # pgmpy's tabu list (default 100) keeps the early C -> F that bnlearn's climb removes; ours
    # keeps it too. x -> y and y -> x tie exactly here, so the two DAGs may orient an edge
    # differently: same score and same equivalence class.
    from pgmpy.causal_discovery import HillClimbSearch

    from affordpcl.bayes.structure import cpdag_edges

    frame = frames["gaussian_test"]
    ours = learn_structure(frame, score="bic-g", restarts=0)
    scorer = LikelihoodScore(frame, "bic")
    search = HillClimbSearch(scoring_method=scorer, return_type="dag", show_progress=False)
    theirs = sorted(search.fit(frame).causal_graph_.edges())
    total = sum(scorer.local_score(c, tuple(p for p, q in theirs if q == c)) for c in frame)
    assert ("C", "F") in ours.edges and ("C", "F") in theirs
    assert ours.score == pytest.approx(total, rel=1e-12)
    nodes = list(frame.columns)
    assert cpdag_edges(ours.edges, nodes) == cpdag_edges(theirs, nodes)
