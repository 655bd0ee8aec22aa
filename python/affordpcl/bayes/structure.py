"""Structure learning: hill climbing or GES with a named score and domain tiers.

Design decisions (pgmpy facts: docs/algorithms.md section 13.9)
---------------------------------------------------------------
* Scores by name: ``bic`` / ``aic`` (discrete, P2 eq. 6), ``bge``
  (Gaussian, :class:`~affordpcl.bayes.scores.BGe`), ``bic-g`` (Gaussian),
  ``bic-cg`` / ``aic-cg`` (mixed: conditional linear Gaussian). All but BGe
  are :class:`~affordpcl.bayes.local_scores.LikelihoodScore` (sufficient
  statistics computed once; bnlearn's conventions), not pgmpy's scores, which
  recompute every local score from the data frame and whose CG variant uses
  unbiased covariances (see local_scores).
* Mixed data are learned as conditional linear Gaussian networks: every
  continuous -> discrete edge is forbidden (pgmpy's CG scores would score
  them).
* Tiers (``temporal_order``): a variable may only have parents in its own or
  earlier tiers. Plain greedy HC stalls in local optima on affordance-like
  networks; tiers ({object features, action} -> {effects}) fix that, so the
  command line applies them by default to interaction logs, with O <-> A
  edges forbidden too (the motivational system picks actions independently
  of the object).
* HC (pgmpy's, from the empty graph) is followed by seeded random restarts
  that keep the best-scoring graph: tiers alone leave the orientation inside
  a tier to a greedy search that can stall (measured in benchmarks/README.md).
* HC is :func:`affordpcl.bayes.search.hill_climb`: pgmpy's moves, tabu list and
  stopping rule, with cached local scores and incremental move scores (pgmpy's
  took 41 s on alarm); ties go to a fixed move order, not to set order.
  GES (pgmpy's; a cross-check) takes no
  constraints in pgmpy, so for GES forbidden parent sets get a score of
  -1e12 per forbidden parent (:class:`ConstrainedScore`), and a forbidden
  edge that GES's DAG extension still orients the wrong way (an undirected
  edge of its CPDAG) is reversed when that keeps the graph acyclic.
* Columns are renamed to ``v000, v001, ...`` inside the search (pgmpy's
  GES and scores need nothing of the names).
* pgmpy's GES breaks ties between equally scored moves through Python ``set``
  order, which depends on ``PYTHONHASHSEED``; set it for run-to-run identical
  GES graphs. Hill climbing does not depend on it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import partial

import networkx as nx
import numpy as np
import pandas as pd
from pgmpy.causal_discovery import GES
from pgmpy.structure_score import BaseStructureScore

from .choices import METHODS, SCORE_NAMES
from .local_scores import LikelihoodScore
from .scores import BGe
from .search import hill_climb
from .table import CONTINUOUS, DISCRETE

#: score name -> (scorer class taking the data frame, the data it accepts)
SCORES = {
    "bic": (partial(LikelihoodScore, penalty="bic"), DISCRETE),
    "aic": (partial(LikelihoodScore, penalty="aic"), DISCRETE),
    "bge": (BGe, CONTINUOUS),
    "bic-g": (partial(LikelihoodScore, penalty="bic"), CONTINUOUS),
    "bic-cg": (partial(LikelihoodScore, penalty="bic"), "mixed"),
    "aic-cg": (partial(LikelihoodScore, penalty="aic"), "mixed"),
}
if tuple(SCORES) != SCORE_NAMES:
    raise ImportError("bayes.choices.SCORE_NAMES and structure.SCORES name different scores")
FORBIDDEN_PENALTY = -1e12
#: of the hill-climbing restarts, how many start from the empty graph (the others from the
#: best graph so far, perturbed)
EMPTY_STARTS = 2

#: column-name conventions of interaction logs, for the default tiers
ACTION_PREFIX = "action"
EFFECT_NAMES = frozenset(
    {
        "distance",
        "displacement",
        "rotation",
        "moved",
        "move",
        "force",
        "gripper_dist",
        "gripper_distance",
        "contact",
        "lift",
        "slip",
    }
)
EFFECT_PREFIXES = (
    "effect_",
    "move_",
    "moved_",
    "distance_",
    "displacement_",
    "rotation_",
    "force_",
)


@dataclass
class Structure:
    """A learned DAG.

    Attributes
    ----------
    nodes : list of str
    edges : list of (parent, child), sorted
    score_name : str
    score : float
        Total score of the DAG under `score_name` (higher is better).
    method : str
    kinds : dict
        Variable -> "discrete" / "continuous".
    tiers : list of list of str
    forbidden : set of (parent, child)
    """

    nodes: list
    edges: list
    score_name: str
    score: float
    method: str
    kinds: dict
    tiers: list = field(default_factory=list)
    forbidden: set = field(default_factory=set)

    def parents(self, node) -> list:
        return sorted(p for p, c in self.edges if c == node)

    def to_dict(self) -> dict:
        return {
            "nodes": list(self.nodes),
            "edges": [list(e) for e in self.edges],
            "score": self.score_name,
            "score_value": self.score,
            "method": self.method,
            "kinds": dict(self.kinds),
            "tiers": [list(t) for t in self.tiers],
        }


def parse_tiers(spec: str) -> list:
    """Tiers from ``"a,b,c > d,e > f"`` (earlier tiers may be parents of later ones)."""
    tiers = [[name.strip() for name in part.split(",") if name.strip()] for part in spec.split(">")]
    if any(not tier for tier in tiers):
        raise ValueError(f"tier spec {spec!r} has an empty tier (expected 'a,b > c,d')")
    names = [n for tier in tiers for n in tier]
    if len(set(names)) != len(names):
        raise ValueError(f"tier spec {spec!r} names a variable twice")
    return tiers


def is_effect(name: str) -> bool:
    return name in EFFECT_NAMES or name.startswith(EFFECT_PREFIXES)


def is_action(name: str) -> bool:
    return name == ACTION_PREFIX or name.startswith(ACTION_PREFIX + "_")


def default_tiers(columns) -> tuple:
    """Interaction-log defaults: (tiers, forbidden edges).

    Object features and action variables (``action``, ``action_*``) form the
    first tier, effects (:data:`EFFECT_NAMES`, :data:`EFFECT_PREFIXES`) the
    second; every object <-> action edge is forbidden. A table with no action
    column or no effect column gets no constraints.
    """
    columns = list(columns)
    actions = [c for c in columns if is_action(c)]
    effects = [c for c in columns if is_effect(c)]
    objects = [c for c in columns if c not in actions and c not in effects]
    if not actions or not effects:
        return [], set()
    forbidden = {(o, a) for o in objects for a in actions} | {
        (a, o) for o in objects for a in actions
    }
    return [objects + actions, effects], forbidden


def clg_forbidden(kinds: dict) -> set:
    """Every continuous -> discrete edge (outside the CLG family)."""
    return {
        (c, d)
        for c, kc in kinds.items()
        for d, kd in kinds.items()
        if kc == CONTINUOUS and kd == DISCRETE
    }


def tier_forbidden(tiers) -> set:
    """Edges from a later tier back to an earlier one."""
    return {
        (late, early)
        for i, tier in enumerate(tiers)
        for later in tiers[i + 1 :]
        for early in tier
        for late in later
    }


class ConstrainedScore(BaseStructureScore):
    """A score that makes forbidden parents prohibitively bad (for GES)."""

    _tags = {
        "name": "constrained",
        "supported_datatype": None,
        "default_for": None,
        "is_parameteric": False,
    }

    def __init__(self, inner: BaseStructureScore, forbidden):
        super().__init__(inner.data)
        self.inner, self.forbidden = inner, frozenset(forbidden)

    def _local_score(self, variable, parents) -> float:
        # the inner score sees only the allowed parents: a continuous parent of a discrete
        # node is outside what the CLG scores define
        allowed = tuple(p for p in parents if (p, variable) not in self.forbidden)
        bad = len(parents) - len(allowed)
        return self.inner.local_score(variable, allowed) + FORBIDDEN_PENALTY * bad


def _score_object(score: str, data: pd.DataFrame) -> BaseStructureScore:
    return SCORES[score][0](data)


def _check_kinds(score: str, kinds: dict) -> None:
    wanted = SCORES[score][1]
    if wanted == "mixed":
        return
    wrong = [c for c, k in kinds.items() if k != wanted]
    if wrong:
        hint = (
            "discretise them (--discretize) or use bic-cg/aic-cg"
            if wanted == DISCRETE
            else "use bic-cg/aic-cg for mixed tables"
        )
        raise ValueError(f"score {score!r} needs {wanted} variables but {wrong} are not; {hint}")


def _kinds_from_dtypes(frame: pd.DataFrame) -> dict:
    return {
        c: DISCRETE if isinstance(frame[c].dtype, pd.CategoricalDtype) else CONTINUOUS
        for c in frame.columns
    }


def _try_add(dag: nx.DiGraph, u, v, forbidden) -> bool:
    """Add u -> v unless it is forbidden or closes a cycle; whether it was added."""
    if (u, v) in forbidden:
        return False
    dag.add_edge(u, v)
    if nx.is_directed_acyclic_graph(dag):
        return True
    dag.remove_edge(u, v)
    return False


def _repair(dag: nx.DiGraph, forbidden: set) -> nx.DiGraph:
    """Reverse (or, if that makes a cycle, drop) edges that break the constraints."""
    for u, v in sorted(e for e in dag.edges() if e in forbidden):
        dag.remove_edge(u, v)
        _try_add(dag, v, u, forbidden)
    return dag


def learn_structure(
    frame: pd.DataFrame,
    score: str = "bic",
    method: str = "hc",
    tiers=None,
    forbidden=(),
    restarts: int = 10,
    seed: int = 0,
    tabu_length: int = 100,
    max_indegree: int | None = None,
    epsilon: float = 1e-4,
    progress=None,
) -> Structure:
    """Learn a DAG from a typed table (see :func:`~affordpcl.bayes.table.prepare`).

    Parameters
    ----------
    frame : pandas.DataFrame
        Categorical columns are discrete, float columns continuous.
    score : {"bic", "aic", "bge", "bic-g", "bic-cg", "aic-cg"}
    method : {"hc", "ges"}
        Hill climbing (tabu list, from the empty graph) or GES.
    tiers : list of list of str, optional
        Temporal tiers; variables not named are unconstrained.
    forbidden : iterable of (parent, child)
        Extra forbidden edges. Continuous -> discrete edges are always added.
    restarts : int, default 10
        Hill climbing only: after the first climb, this many random restarts,
        each from the best graph so far perturbed by n (number of variables)
        random legal edge additions, deletions or reversals; the best-scoring
        result is kept. Greedy HC stalls in local optima
        (docs/algorithms.md section 13.9 item 5).
    seed : int, default 0
        Seed of the restarts' perturbations and of the order in which each climb
        prefers equally scored moves.
    tabu_length, max_indegree, epsilon
        Hill-climbing parameters (pgmpy's).
    progress : callable, optional
        Hill climbing only: called with one line of text after every climb
        and about every 5 s within a long one.

    Returns
    -------
    Structure
    """
    if score not in SCORES:
        raise ValueError(f"unknown score {score!r}; choose one of {sorted(SCORES)}")
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; choose one of {METHODS}")
    if restarts < 0:
        raise ValueError(f"restarts must be >= 0, not {restarts}")
    if frame.shape[0] == 0:
        raise ValueError("empty table: no rows")
    kinds = _kinds_from_dtypes(frame)
    _check_kinds(score, kinds)
    tiers = [list(t) for t in (tiers or [])]
    unknown = sorted(
        {n for t in tiers for n in t} - set(frame.columns)
        | {n for e in forbidden for n in e} - set(frame.columns)
    )
    if unknown:
        raise ValueError(
            f"unknown column(s) {unknown} in the tiers or forbidden edges; "
            f"the table has {list(frame.columns)}"
        )
    all_forbidden = set(map(tuple, forbidden)) | clg_forbidden(kinds) | tier_forbidden(tiers)

    # The search runs on the statsmodels-safe column names, and so do its constraints.
    safe = _safe_names(frame.columns)
    data = frame.rename(columns=safe)
    scorer = _score_object(score, data)
    safe_forbidden = {(safe[u], safe[v]) for u, v in all_forbidden}
    if method == "hc":
        dag = _hill_climb_with_restarts(
            data,
            scorer,
            safe_forbidden,
            restarts,
            seed,
            tabu_length,
            max_indegree,
            epsilon,
            progress,
        )
    else:
        dag = _ges(data, scorer, safe_forbidden)
    dag.add_nodes_from(safe.values())
    back = {v: k for k, v in safe.items()}
    edges = sorted((back[u], back[v]) for u, v in dag.edges())
    return Structure(
        nodes=list(frame.columns),
        edges=edges,
        score_name=score,
        score=_total(scorer, dag),
        method=method,
        kinds=kinds,
        tiers=tiers,
        forbidden=all_forbidden,
    )


def _safe_names(columns) -> dict:
    """Column name -> ``v000, v001, ...``: pgmpy's Gaussian scores build statsmodels formulas
    from column names, which fail on names such as ``"obj size"``."""
    return {name: f"v{k:03d}" for k, name in enumerate(columns)}


def _hill_climb_with_restarts(
    data, scorer, forbidden, restarts, seed, tabu_length, max_indegree, epsilon, progress=None
) -> nx.DiGraph:
    """Hill climbing from the empty graph, then `restarts` seeded random restarts: the first
    :data:`EMPTY_STARTS` from the empty graph with tied moves preferred in a seeded random order,
    the others from the best graph so far perturbed by one random legal move per variable; the
    best-scoring graph is kept (it must beat the best by more than `epsilon`). The scorer's
    cache serves all climbs."""
    started = time.monotonic()

    def climb(start, label, k):
        within = None
        if progress is not None:
            within = lambda it, n_edges, s: progress(  # noqa: E731
                f"{label}: {it} moves, {n_edges} edges, {time.monotonic() - started:.0f} s"
            )
        # the first climb prefers tied moves in column order, each restart in its own seeded
        # random order (search.py)
        tie_seed = None if k == 0 else (seed, k)
        return _hill_climb(
            data, scorer, forbidden, start, tabu_length, max_indegree, epsilon, within, tie_seed
        )

    def report(label, dag, score):
        if progress is not None:
            progress(
                f"{label} done: {dag.number_of_edges()} edges, score {score:.2f}, best "
                f"{best:.2f}, {time.monotonic() - started:.1f} s"
            )

    dag = climb(None, f"climb 1/{restarts + 1}", 0)
    best = _total(scorer, dag)
    report(f"climb 1/{restarts + 1}", dag, best)
    rng = np.random.default_rng(seed)
    for k in range(restarts):
        label = f"climb {k + 2}/{restarts + 1}"
        # the first EMPTY_STARTS restarts climb from the empty graph again, preferring tied
        # moves in another order (on alarm that order decides more than any perturbation)
        start = (
            None if k < EMPTY_STARTS else _perturb(dag, forbidden, rng, n_moves=len(data.columns))
        )
        candidate = climb(start, label, k + 1)
        score = _total(scorer, candidate)
        if score > best + epsilon:
            dag, best = candidate, score
        report(label, candidate, score)
    return dag


def _ges(data, scorer, forbidden) -> nx.DiGraph:
    """pgmpy's GES, which takes no constraints: forbidden parents are scored away
    (:class:`ConstrainedScore`) and forbidden edges it still orients are repaired."""
    search_score = ConstrainedScore(scorer, forbidden) if forbidden else scorer
    dag = nx.DiGraph(
        GES(scoring_method=search_score, return_type="dag").fit(data).causal_graph_.edges()
    )
    return _repair(dag, forbidden)


def _total(scorer, dag: nx.DiGraph) -> float:
    return float(
        sum(scorer.local_score(v, tuple(sorted(dag.predecessors(v)))) for v in dag.nodes())
    )


def _hill_climb(
    data, scorer, forbidden, start, tabu_length, max_indegree, epsilon, progress=None, tie_seed=None
) -> nx.DiGraph:
    """One climb (:func:`~affordpcl.bayes.search.hill_climb`) on names rather than indices."""
    columns = list(data.columns)
    index = {name: k for k, name in enumerate(columns)}
    blocked = np.zeros((len(columns), len(columns)), bool)
    for u, v in forbidden:
        blocked[index[u], index[v]] = True
    start_edges = [] if start is None else [(index[u], index[v]) for u, v in start.edges()]
    edges = hill_climb(
        scorer,
        len(columns),
        blocked,
        start=start_edges,
        tabu_length=tabu_length,
        max_indegree=max_indegree,
        epsilon=epsilon,
        progress=progress,
        tie_seed=tie_seed,
    )
    dag = nx.DiGraph()
    dag.add_nodes_from(columns)
    dag.add_edges_from(sorted((columns[u], columns[v]) for u, v in edges))
    return dag


def _perturb(dag: nx.DiGraph, forbidden, rng, n_moves: int) -> nx.DiGraph:
    """`n_moves` random legal moves (add, delete or reverse one edge) from `dag`."""
    out = dag.copy()
    nodes = sorted(out.nodes())
    for _ in range(n_moves):
        u, v = (nodes[k] for k in rng.choice(len(nodes), size=2, replace=False))
        if out.has_edge(v, u):
            u, v = v, u
        if out.has_edge(u, v):  # delete it, or reverse it (half the time, when legal)
            out.remove_edge(u, v)
            if rng.random() < 0.5 and not _try_add(out, v, u, forbidden):
                out.add_edge(u, v)
        else:
            _try_add(out, u, v, forbidden)
    return out


def structure_score(frame: pd.DataFrame, edges, score: str) -> float:
    """Total score of a given DAG (list of (parent, child)) on a typed table."""
    if score not in SCORES:
        raise ValueError(f"unknown score {score!r}; choose one of {sorted(SCORES)}")
    safe = _safe_names(frame.columns)
    scorer = _score_object(score, frame.rename(columns=safe))
    parents = {c: sorted(safe[p] for p, q in edges if q == c) for c in frame.columns}
    return float(sum(scorer.local_score(safe[c], tuple(parents[c])) for c in frame.columns))


def shd(true_edges, learned_edges) -> int:
    """Structural Hamming distance between two DAGs: missing + extra + reversed edges.

    A reversed edge counts once (as pgmpy's ``SHD``).
    """
    truth = {tuple(e) for e in true_edges}
    learned = {tuple(e) for e in learned_edges}
    skeleton = lambda edges: {frozenset(e) for e in edges}  # noqa: E731
    reversed_ = sum(1 for u, v in learned if (v, u) in truth and (u, v) not in truth)
    return len(skeleton(truth) ^ skeleton(learned)) + reversed_


def cpdag_edges(edges, nodes) -> tuple:
    """(directed, undirected) edge sets of the CPDAG (Markov equivalence class) of a DAG."""
    from pgmpy.base import DAG

    dag = DAG()
    dag.add_nodes_from(nodes)
    dag.add_edges_from(edges)
    pdag = dag.to_pdag()
    return set(pdag.directed_edges), {frozenset(e) for e in pdag.undirected_edges}
