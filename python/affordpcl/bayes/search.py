"""Tabu hill climbing over DAGs with cached local scores and incremental move scores.

The moves, their legality, the tabu list and the stopping rule are pgmpy's ``HillClimbSearch``
(add, remove or reverse one edge; the best move while it gains at least `epsilon`; the last
`tabu_length` moves' inverses are forbidden; an indegree limit). What differs is the cost:

* The score change of adding or removing ``X -> Y`` depends only on Y's parent set, so one
  matrix holds them all (column Y: every X), and a move recomputes only the columns of the
  nodes whose parents changed (one or two), from local scores cached on (node, parent set)
  by the scorer. A reversal's change is the sum of two entries of that matrix.
* Legality is array algebra on the adjacency and reachability matrices: adding X -> Y closes
  a cycle iff Y reaches X; reversing X -> Y does iff another child of X reaches Y. pgmpy
  runs a graph search per candidate instead (``all_simple_paths`` per reversal, exponential
  on dense graphs).
* Ties (moves whose gains agree to 1e-9 relative, such as X -> Y and Y -> X from an empty
  graph under a score-equivalent score) go to the first move in a seeded random order, so
  the result does not depend on ``PYTHONHASHSEED`` or on rounding noise in the scores (pgmpy
  breaks them through Python set order). The order is random rather than by column index:
  on alarm, "the earlier column is the parent" oriented edges systematically and one climb
  ended 450 (BIC) below pgmpy's.
"""

from __future__ import annotations

import time
from collections import deque

import numpy as np

TIE = 1e-9
ADD, REMOVE, FLIP = 0, 1, 2


def reachability(adjacency: np.ndarray) -> np.ndarray:
    """reach[i, j]: a directed path of one or more edges leads from i to j (a DAG's closure)."""
    n = len(adjacency)
    reach = adjacency.copy()
    order = _topological_order(adjacency)
    for node in reversed(order):  # children before parents
        children = np.flatnonzero(adjacency[node])
        if len(children):
            reach[node] |= reach[children].any(axis=0)
    assert not reach[np.arange(n), np.arange(n)].any()
    return reach


def _topological_order(adjacency: np.ndarray) -> list:
    indegree = adjacency.sum(axis=0).astype(int)
    ready = deque(np.flatnonzero(indegree == 0).tolist())
    order = []
    while ready:
        node = ready.popleft()
        order.append(node)
        for child in np.flatnonzero(adjacency[node]):
            indegree[child] -= 1
            if indegree[child] == 0:
                ready.append(child)
    if len(order) != len(adjacency):
        raise ValueError("the start graph has a cycle")
    return order


class _Climb:
    """The state of one climb: adjacency, reachability and the gain matrix."""

    def __init__(self, scorer, n, forbidden, start, max_indegree):
        self.scorer, self.n, self.forbidden = scorer, n, forbidden
        self.max_indegree = np.inf if max_indegree is None else max_indegree
        self.adjacency = np.zeros((n, n), bool)
        for u, v in start:
            self.adjacency[u, v] = True
        self.reach = reachability(self.adjacency)
        # gain[x, y]: score change of toggling x in y's parents (add if absent, remove if present)
        self.gain = np.full((n, n), -np.inf)
        for y in range(n):
            self._update_column(y)

    def parents(self, y) -> frozenset:
        return frozenset(np.flatnonzero(self.adjacency[:, y]).tolist())

    def _update_column(self, y) -> None:
        parents = self.parents(y)
        base = self.scorer.score_of(y, parents)
        column = np.full(self.n, -np.inf)
        for x in parents:
            column[x] = self.scorer.score_of(y, parents - {x}) - base
        if len(parents) + 1 <= self.max_indegree:
            candidates = [x for x in range(self.n) if x != y and x not in parents]
            candidates = [x for x in candidates if not self.forbidden[x, y]]
            column[candidates] = self.scorer.scores_with_one_more(y, parents, candidates) - base
        column[np.isnan(column)] = -np.inf  # -inf - -inf: neither state is possible
        self.gain[:, y] = column

    def best_move(self, tabu, priority):
        a, reach, n = self.adjacency, self.reach, self.n
        indegree_ok = a.sum(axis=0) + 1 <= self.max_indegree
        add_ok = ~a & ~a.T & ~reach.T & ~self.forbidden & ~tabu[ADD]
        np.fill_diagonal(add_ok, False)
        remove_ok = a & ~tabu[REMOVE]
        # reversing x -> y closes a cycle iff another child of x reaches y (reach[y, y] is
        # False, so y's own row adds nothing); a loop over parents, no BLAS matrix product
        other_path = np.zeros((n, n), bool)
        for x in np.flatnonzero(a.any(axis=1)):
            other_path[x] = reach[a[x]].any(axis=0)
        flip_ok = (
            a
            & ~other_path
            & ~tabu[FLIP]
            & ~tabu[FLIP].T
            & ~self.forbidden.T
            & indegree_ok[:, None]  # x gains the parent y
        )
        gains = np.full((3, n, n), -np.inf)
        gains[ADD][add_ok] = self.gain[add_ok]
        gains[REMOVE][remove_ok] = self.gain[remove_ok]
        with np.errstate(invalid="ignore"):  # +inf + -inf: a reversal out of an impossible
            flips = self.gain.T + self.gain  # state, set to -inf next: no warning for it
        flips[np.isnan(flips)] = -np.inf
        gains[FLIP][flip_ok] = flips[flip_ok]
        best = gains.max()
        if not np.isfinite(best):
            return None, best
        ties = np.flatnonzero(gains.ravel() >= best - TIE * max(1.0, abs(best)))
        chosen = ties[np.argmax(priority[ties])]
        kind, x, y = np.unravel_index(chosen, gains.shape)
        return (int(kind), int(x), int(y)), float(gains[kind, x, y])

    def apply(self, kind, x, y) -> None:
        if kind == ADD:
            self.adjacency[x, y] = True
            # everything that reaches x (and x) now reaches everything y reaches (and y)
            sources = self.reach[:, x].copy()
            sources[x] = True
            targets = self.reach[y].copy()
            targets[y] = True
            self.reach |= np.outer(sources, targets)
            self._update_column(y)
        else:
            self.adjacency[x, y] = False
            if kind == FLIP:
                self.adjacency[y, x] = True
            self.reach = reachability(self.adjacency)
            self._update_column(y)
            if kind == FLIP:
                self._update_column(x)


def hill_climb(
    scorer,
    n: int,
    forbidden: np.ndarray,
    start=(),
    tabu_length: int = 100,
    max_indegree: int | None = None,
    epsilon: float = 1e-4,
    max_iter: int = 1_000_000,
    progress=None,
    tie_seed=None,
) -> set:
    """Greedy tabu hill climbing from `start`; the edges (parent, child) as column indices.

    Parameters
    ----------
    scorer : IndexedScore
        ``scorer.score_of(child, frozenset(parents))``.
    n : int
        Number of variables (columns 0..n-1).
    forbidden : bool array (n, n)
        ``forbidden[x, y]``: the edge x -> y may not be added (nor made by a reversal).
    start : iterable of (int, int)
        The start DAG's edges (none forbidden).
    progress : callable, optional
        ``progress(iterations, n_edges, seconds)`` about every 5 s of a long climb.
    tie_seed : int or sequence of int, optional
        Seeds a random order in which tied moves are preferred; None (default): additions,
        removals, reversals, each by column index of x, then y.
    """
    forbidden = np.asarray(forbidden, bool)
    if forbidden.shape != (n, n):
        raise ValueError(f"forbidden must be {n} x {n}, not {forbidden.shape}")
    climb = _Climb(scorer, n, forbidden, start, max_indegree)
    tabu_list = deque(maxlen=tabu_length)
    if tie_seed is None:  # the fixed order: additions, removals, reversals; x, then y
        priority = -np.arange(3 * n * n)
    else:
        priority = np.random.default_rng(tie_seed).permutation(3 * n * n)
    started = last_report = time.monotonic()
    for iteration in range(int(max_iter)):
        tabu = np.zeros((3, n, n), bool)
        for kind, x, y in tabu_list:
            tabu[kind, x, y] = True
        move, gain = climb.best_move(tabu, priority)
        if move is None or gain < epsilon:
            break
        kind, x, y = move
        climb.apply(kind, x, y)
        # pgmpy's tabu entries: the inverse of an addition or removal, the reversal itself
        tabu_list.append({ADD: (REMOVE, x, y), REMOVE: (ADD, x, y), FLIP: (FLIP, x, y)}[kind])
        now = time.monotonic()
        if progress is not None and now - last_report >= 5.0:
            progress(iteration + 1, int(climb.adjacency.sum()), now - started)
            last_report = now
    return {(int(u), int(v)) for u, v in zip(*np.nonzero(climb.adjacency))}
