"""JointSVM at scale: the exact dual against the approximate primal (Nystroem landmarks,
docs/algorithms.md section 8.11), benchmarks/README.md section "JointSVM at scale".

Two parts, in one run or separately (--part):

accuracy  The transfer protocol of `affordpcl evaluate` (benchmarks/README.md, "Transfer
          to real meshes"): train on sphere views of the built-in corpus (the shared objects'
          twins left out, as `evaluate` does), test on the shared corpus's 200 real meshes
          seen in table scenes through the scene pipeline (10 views each), but trained on
          --accuracy-size views at once (a seeded draw of 68 views per object; `evaluate`
          draws ~550) with every solver. Mean object S and the per-affordance AUC of the
          presence scores, exactly as `evaluate` computes them (`train_test`, one run whose
          balanced draw takes every view).
scale     Fit time (median of --repeats up to 5,000 views, one fit above), peak memory
          (ru_maxrss of a fresh child process that builds the data and fits: what a user
          holding X and fitting needs) and S / per-affordance AUC on held-out objects, at
          --sizes views. Views are resampled from the built-in corpus's real sphere views
          of 75 % of the objects (each synthetic view: the pair histogram of a real view
          redrawn as a multinomial with that view's pair count, so it has the descriptor's
          288 dimensions, sparsity and labels); the test set is every real view of the other
          25 % of the objects. The exact dual runs only where its n x n matrix fits
          (--dual-max, default 20,000: 3.2 GB).

Defaults fit the JointSVM with its own defaults (threshold "roc": 5 held-out fits plus the
final one), solver forced per row. Needs /work/shared/data/objects for the accuracy part.

    PYTHONPATH=python .venv/bin/python benchmarks/joint_svm_scale.py --json out.json
"""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import multiprocessing
import os
import resource
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from learning import grouped_split, metrics, subset  # the same metrics as there

SHARED_OBJECTS = os.path.join("..", "shared", "data", "objects")
CACHE = os.path.join("build", "bench-cache", "views")
TRAIN_VIEWS_PER_OBJECT = 68  # 297 objects x 68 = 20,196 sphere views
TEST_VIEWS_PER_OBJECT = 10
REPEAT_LIMIT = 5_000  # larger fits are timed once


# ----------------------------------------------------------------------------- data


def transfer_views(shared: str):
    """(training views of the built-in corpus without the shared objects' twins, test scene
    views of the shared corpus), both from the view cache."""
    from affordpcl.corpus import builtin_corpus, load_corpus
    from affordpcl.corpus.overlap import drop_shared_objects
    from affordpcl.corpus.views import ViewParams, corpus_views

    test_corpus = load_corpus(shared)
    train_corpus, _ = drop_shared_objects(builtin_corpus(seed=0), [test_corpus])
    train = corpus_views(
        train_corpus,
        params=ViewParams(n_views=TRAIN_VIEWS_PER_OBJECT),
        mode="sphere",
        seed=0,
        cache_dir=CACHE,
        progress=False,
    )
    test = corpus_views(
        test_corpus,
        params=ViewParams(n_views=TEST_VIEWS_PER_OBJECT),
        mode="scene",
        seed=0,
        cache_dir=CACHE,
        progress=False,
        unseen="skip",
    )
    return train, test


def builtin_views():
    from affordpcl.corpus import builtin_corpus
    from affordpcl.corpus.views import ViewParams, corpus_views

    return corpus_views(
        builtin_corpus(seed=0),
        params=ViewParams(n_views=TRAIN_VIEWS_PER_OBJECT),
        mode="sphere",
        seed=0,
        cache_dir=CACHE,
        progress=False,
    )


def resampled_views(X: np.ndarray, Y: np.ndarray, size: int, seed: int):
    """`size` synthetic views: real views drawn with replacement, each histogram redrawn
    as a multinomial with the view's own pair count (1 / its smallest non-zero bin). Built
    in chunks into one float64 array, so that the data cost the child's peak memory one copy."""
    rng = np.random.default_rng([seed, size])
    source = rng.integers(0, len(X), size=size)
    out = np.empty((size, X.shape[1]))
    for start in range(0, size, 10_000):
        P = np.asarray(X[source[start : start + 10_000]], dtype=np.float64)
        P /= P.sum(axis=1, keepdims=True)
        smallest = np.where(P > 0, P, np.inf).min(axis=1)
        pairs = np.maximum(np.rint(1.0 / smallest), 50).astype(np.int64)
        out[start : start + len(P)] = rng.multinomial(pairs, P)
    return out, Y[source]


# ----------------------------------------------------------------------------- fits


def make_model(solver: str, n_components: int):
    from affordpcl.learn import JointSVM

    return JointSVM(solver=solver, n_components=n_components)


def _scale_job(solver, n_components, size, repeats, seed) -> dict:
    """In a fresh process: the data, `repeats` timed fits, metrics on held-out objects."""
    views = builtin_views()
    train, test = grouped_split(views.groups, 0.25, seed)
    X, Y = resampled_views(views.X[train], views.Y[train], size, seed)
    times = []
    for _ in range(repeats):
        model = make_model(solver, n_components)
        start = time.perf_counter()
        model.fit(X, Y)
        times.append(time.perf_counter() - start)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    Xt, Yt = views.X[test], views.Y[test]
    scores = metrics(Yt, model.predict_confidence(Xt), model.predict_scores(Xt), views.groups[test])
    return {
        "solver": solver,
        "n_components": n_components if solver != "dual" else None,
        "size": size,
        "seconds": statistics.median(times),
        "all_seconds": times,
        "peak_mb": peak,
        "degree": model.degree_,
        "C": model.C_,
        "n_iter": int(model.n_iter_),
        **scores,
    }


def in_fresh_process(function, *args):
    context = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(max_workers=1, mp_context=context) as pool:
        return pool.submit(function, *args).result()


def _accuracy_job(solver, n_components, size, seed, shared) -> dict:
    from affordpcl.evaluate.protocols import train_test

    train, test = transfer_views(shared)
    train = train.subset(subset(len(train), min(size, len(train)), seed))
    start = time.perf_counter()
    result = train_test(
        train,
        test,
        estimator=make_model(solver, n_components),
        runs=1,
        per_affordance=10**9,  # the balanced draw takes every view
        seed=seed,
        progress=False,
    )
    seconds = time.perf_counter() - start
    return {
        "solver": solver,
        "n_components": n_components if solver != "dual" else None,
        "size": len(train),
        "seconds": seconds,
        "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "object_S": result.mean_similarity,
        "auc_per_affordance": result.affordance_auc_mean,
        "auc_pooled": result.roc.auc_mean,
        "affordance_auc": {k: r.auc_mean for k, r in result.affordance_roc.items()},
        "affordance_S": dict(zip(result.affordances, map(float, result.affordance_similarity))),
    }


# ----------------------------------------------------------------------------- output


def _label(row) -> str:
    return "dual (exact)" if row["solver"] == "dual" else f"primal, m = {row['n_components']}"


def print_accuracy(rows) -> None:
    exact = next((r for r in rows if r["solver"] == "dual"), None)
    print("\ntransfer protocol (built-in -> shared objects)")
    print(
        "| solver | views | fit+predict s | peak MB | object S | AUC per affordance | AUC pooled "
        "| max abs diff of affordance AUC vs exact |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        diff = "-"
        if exact is not None and r is not exact:
            gap = max(abs(r["affordance_auc"][k] - v) for k, v in exact["affordance_auc"].items())
            diff = f"{gap:.3f}"
        print(
            f"| {_label(r)} | {r['size']:,} | {r['seconds']:.1f} | {r['peak_mb']:.0f} | "
            f"{r['object_S']:.3f} | {r['auc_per_affordance']:.3f} | {r['auc_pooled']:.3f} | "
            f"{diff} |"
        )
    for r in rows:
        print(
            _label(r),
            "per affordance AUC:",
            ", ".join(f"{k} {v:.3f}" for k, v in r["affordance_auc"].items()),
        )


def print_scale(rows) -> None:
    print("\nscale (resampled built-in views; metrics on held-out objects' real views)")
    print(
        "| solver | views | fit s (median) | peak MB | S | object S | AUC per affordance | "
        "AUC pooled | iterations |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(
            f"| {_label(r)} | {r['size']:,} | {r['seconds']:.1f} | {r['peak_mb']:.0f} | "
            f"{r['S']:.3f} | {r['object_S']:.3f} | {r['auc_mean']:.3f} | {r['auc_pooled']:.3f} | "
            f"{r['n_iter']} |"
        )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--part", choices=("accuracy", "scale", "all"), default="all")
    parser.add_argument("--sizes", type=int, nargs="+", default=[5000, 20000, 50000, 200000])
    parser.add_argument("--components", type=int, nargs="+", default=[2000])
    parser.add_argument(
        "--skip-exact-accuracy", action="store_true", help="accuracy part: approximate rows only"
    )
    parser.add_argument("--accuracy-size", type=int, default=20000)
    parser.add_argument("--dual-max", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--shared", default=SHARED_OBJECTS)
    parser.add_argument("--json", default=None)
    args = parser.parse_args(argv)
    out = {"accuracy": [], "scale": []}
    if args.part in ("accuracy", "all"):
        if not os.path.isdir(args.shared):
            print(f"no shared corpus at {args.shared}: accuracy part skipped")
        else:
            configs = [] if args.skip_exact_accuracy else [("dual", 1)]
            configs += [("primal_approx", m) for m in args.components]
            for solver, m in configs:
                row = in_fresh_process(
                    _accuracy_job, solver, m, args.accuracy_size, args.seed, args.shared
                )
                print(json.dumps(row), flush=True)
                out["accuracy"].append(row)
            print_accuracy(out["accuracy"])
    if args.part in ("scale", "all"):
        for size in args.sizes:
            configs = ([("dual", 1)] if size <= args.dual_max else []) + [
                ("primal_approx", m) for m in args.components
            ]
            repeats = args.repeats if size <= REPEAT_LIMIT else 1
            for solver, m in configs:
                row = in_fresh_process(_scale_job, solver, m, size, repeats, args.seed)
                print(json.dumps(row), flush=True)
                out["scale"].append(row)
        print_scale(out["scale"])
    if args.json:
        with open(args.json, "w") as stream:
            json.dump(out, stream, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
