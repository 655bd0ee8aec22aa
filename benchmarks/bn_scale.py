"""Structure learning at scale: alarm against pgmpy's plain hill climbing, and wide Gaussian tables.

* alarm (37 discrete variables, 46 edges; pgmpy's copy of bnlearn's network), rows sampled by
  pgmpy (seed 0): pgmpy's ``HillClimbSearch`` (BIC, its defaults: one climb, tabu list 100)
  against ``learn_structure(score="bic")`` (our hill climbing with 10 seeded restarts, the
  default; seeds 0..repeats-1) and one climb of ours, all timed in this run; medians of
  `--repeats` runs, their ratios, and SHD / edge F1 against the true DAG.
* wide: a random linear Gaussian DAG on `--columns` variables (each node up to 3 parents among
  earlier ones, coefficients +-U(0.5, 1.2), unit noise, every column rescaled to sd 1; seeded),
  `--rows` rows, learned with bic-cg (no tiers, as ``learn-bn --score bic-cg --tiers none``),
  bge and bic-g.

    PYTHONPATH=python .venv/bin/python benchmarks/bn_scale.py [--repeats 3] [--columns 100]
        [--rows 10000] [--skip-pgmpy]
"""

from __future__ import annotations

import argparse
import statistics
import time
import warnings

import numpy as np
import pandas as pd

from affordpcl.bayes import learn_structure, shd


def edge_f1(truth, learned) -> float:
    """F1 of directed edges (a reversed edge is a miss and an extra)."""
    truth, learned = set(map(tuple, truth)), set(map(tuple, learned))
    hits = len(truth & learned)
    return 2 * hits / (len(truth) + len(learned)) if truth or learned else 1.0


def alarm(rows: int, seed: int = 0):
    from pgmpy.utils import get_example_model

    model = get_example_model("alarm")
    frame = model.simulate(rows, seed=seed, show_progress=False)
    frame = frame[sorted(frame.columns)].astype(str).astype("category")
    return frame, sorted(model.edges())


def wide_gaussian(columns: int, rows: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    values, edges = np.empty((rows, columns)), []
    for j in range(columns):
        k = min(j, int(rng.integers(0, 4)))
        parents = rng.choice(j, size=k, replace=False) if k else []
        x = rng.normal(size=rows)
        for p in parents:
            x += rng.choice([-1, 1]) * rng.uniform(0.5, 1.2) * values[:, p]
            edges.append((f"x{p:03d}", f"x{j:03d}"))
        values[:, j] = x / x.std()
    return pd.DataFrame(values, columns=[f"x{j:03d}" for j in range(columns)]), sorted(edges)


def timed(function, repeats: int):
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
    return statistics.median(times), times, result


def pgmpy_hill_climbing(frame):
    from pgmpy.causal_discovery import HillClimbSearch

    search = HillClimbSearch(scoring_method="bic-d", return_type="dag", show_progress=False)
    return sorted(search.fit(frame).causal_graph_.edges())


def report(label, median, times, truth, edges):
    print(
        f"{label:>44}  median {median:7.2f} s  ({', '.join(f'{t:.2f}' for t in times)})  "
        f"SHD {shd(truth, edges):3d}  edge F1 {edge_f1(truth, edges):.3f}  "
        f"{len(edges)} edges (truth {len(truth)})",
        flush=True,
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--rows-alarm", type=int, default=5000)
    parser.add_argument("--columns", type=int, default=100)
    parser.add_argument("--rows", type=int, default=10000)
    parser.add_argument("--skip-pgmpy", action="store_true")
    args = parser.parse_args()
    warnings.simplefilter("ignore", FutureWarning)

    frame, truth = alarm(args.rows_alarm)
    print(f"alarm: {frame.shape[0]} rows, {frame.shape[1]} variables, {len(truth)} true edges")
    # the restarts' seed changes the result: one run per seed, the median time over the seeds
    times = []
    for seed in range(args.repeats):
        median, _, edges = timed(
            lambda s=seed: learn_structure(frame, score="bic", seed=s).edges, 1
        )
        times.append(median)
        report(f"affordpcl bic, 10 restarts, seed {seed}", median, [median], truth, edges)
    ours = (statistics.median(times), times)
    print(f"{'affordpcl bic, 10 restarts: median':>44}  {ours[0]:7.2f} s")
    one = timed(lambda: learn_structure(frame, score="bic", restarts=0).edges, args.repeats)
    report("affordpcl, one climb", *one[:2], truth, one[2])
    if not args.skip_pgmpy:
        theirs = timed(lambda: pgmpy_hill_climbing(frame), args.repeats)
        report("pgmpy HillClimbSearch bic-d (one climb)", *theirs[:2], truth, theirs[2])
        print(f"{'ratio ours (10 restarts) / pgmpy':>44}  {ours[0] / theirs[0]:.3f}")
        print(f"{'ratio ours (one climb) / pgmpy':>44}  {one[0] / theirs[0]:.3f}")

    wide, wide_truth = wide_gaussian(args.columns, args.rows)
    print(f"wide Gaussian: {wide.shape[0]} rows, {wide.shape[1]} columns, {len(wide_truth)} edges")
    for score in ("bic-cg", "bge", "bic-g"):
        result = timed(lambda s=score: learn_structure(wide, score=s).edges, args.repeats)
        report(f"affordpcl {score} (10 restarts)", *result[:2], wide_truth, result[2])


if __name__ == "__main__":
    main()
