"""Scaling of the parallel steps on a Dask LocalCluster: 1 and 2 workers, throughput and
efficiency, and what a cluster would do for a 10^6-view corpus.

    PYTHONPATH=python .venv/bin/python benchmarks/cluster_scaling.py [--objects 16] [--views 10]
        [--runs 8] [--repeats 3]

Steps, each timed on a LocalCluster of 1 and of 2 worker processes (one thread
each), started here, `--repeats` times (medians printed), and once in this
process with joblib (n_jobs=1) as the named baseline:

* views: `corpus_views` of `--objects` built-in objects x `--views` views, no
  cache (rendering, segmentation of the view, texlets and the histogram);
* evaluation: `train_test`'s `--runs` runs (a balanced draw, a JointSVM fit and
  its predictions per run) on those views, tested on a second seed's views.

Efficiency at 2 workers is throughput(2) / (2 x throughput(1)). The machine
has 2 cores: other work on it lowers the 2-worker number. The extrapolation
takes the measured seconds per view of one worker and assumes the same
per-worker throughput and the 2-worker efficiency on every node.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time


def _timed(step, repeats):
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = step()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", type=int, default=16)
    parser.add_argument("--views", type=int, default=10)
    parser.add_argument("--runs", type=int, default=8)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", metavar="PATH")
    args = parser.parse_args()

    from distributed import LocalCluster

    from affordpcl.corpus import builtin_corpus, corpus_views
    from affordpcl.corpus.views import ViewParams
    from affordpcl.evaluate import train_test
    from affordpcl.learn import JointSVM
    from affordpcl.parallel import on_cluster

    objects = list(builtin_corpus(seed=0, objects_per_family=2))[: args.objects]
    params = ViewParams(n_views=args.views)
    n_views = len(objects) * args.views

    def views(seed=0):
        return corpus_views(objects, params=params, seed=seed, cache_dir=False, progress=False)

    train, test = views(0), views(1)

    def evaluation():
        return train_test(
            train, test, estimator=JointSVM(), runs=args.runs, n_jobs=1, progress=False
        ).to_json()

    def views_all():
        return views(0)

    steps = {"views": (views_all, n_views, "views"), "evaluation": (evaluation, args.runs, "runs")}
    rows, reference = {}, {}
    for name, (step, amount, unit) in steps.items():
        seconds, result = _timed(step, args.repeats)
        reference[name] = result
        rows[name] = {"baseline (this process, n_jobs=1)": seconds}
        for workers in (1, 2):
            with LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
            ) as cluster:
                with on_cluster(cluster.scheduler_address):
                    step()  # warm-up: imports and the model code on the workers
                    seconds, result = _timed(step, args.repeats)
            same = (
                result.X.tobytes() == reference[name].X.tobytes()
                if name == "views"
                else json.dumps(result, sort_keys=True)
                == json.dumps(reference[name], sort_keys=True)
            )
            rows[name][f"{workers} worker(s)"] = seconds
            rows[name][f"{workers} worker(s) same bytes"] = same
        one, two = rows[name]["1 worker(s)"], rows[name]["2 worker(s)"]
        base = rows[name]["baseline (this process, n_jobs=1)"]
        rows[name]["efficiency at 2"] = one / (2 * two)
        same = rows[name]["1 worker(s) same bytes"], rows[name]["2 worker(s) same bytes"]
        print(
            f"{name:10s} {amount} {unit}: baseline {base:.2f} s"
            f" | 1 worker {one:.2f} s ({amount / one:.2f} {unit}/s)"
            f" | 2 workers {two:.2f} s ({amount / two:.2f} {unit}/s, {one / two:.2f}x)"
            f" | efficiency {rows[name]['efficiency at 2']:.2f}"
            f" | same bytes as the baseline at 1, 2 workers: {same[0]}, {same[1]}"
        )
    per_view = rows["views"]["1 worker(s)"] / n_views
    efficiency = rows["views"]["efficiency at 2"]
    for nodes, cores in ((32, 2), (32, 16)):
        minutes = 1e6 * per_view / (nodes * cores * efficiency) / 60
        print(
            f"on paper: 10^6 views on {nodes} nodes x {cores} cores at {per_view * 1e3:.1f} ms per "
            f"view and efficiency {efficiency:.2f}: {minutes:.1f} min"
        )
    if args.json:
        with open(args.json, "w") as out:
            json.dump(
                {"args": vars(args), "seconds_per_view": per_view, "steps": rows}, out, indent=1
            )


if __name__ == "__main__":
    main()
