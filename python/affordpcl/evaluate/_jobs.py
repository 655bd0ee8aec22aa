"""The evaluations' jobs: run in parallel (joblib), returned in order, with a progress bar, and
each with one BLAS thread, so that results do not depend on `n_jobs`.

OpenBLAS orders a product's sums by its thread count, and joblib gives each worker process
cores // n_jobs threads while `n_jobs=1` runs the jobs here with every core's: `evaluate -j 1`
and `-j 2` once differed in the last bit of some confidences (issue 12). One thread per job
makes them identical. At `-j 1` it gives up BLAS's own threads, which did not pay here: on the
shared 2-core machine, a JointSVM fit on 550 views and prediction of 2000 took 0.59 s with one
thread and 1.50 s with two.
"""

from __future__ import annotations

from joblib import Parallel, delayed
from threadpoolctl import threadpool_limits
from tqdm.auto import tqdm


def _with_one_blas_thread(function, args, kwargs):
    with threadpool_limits(limits=1, user_api="blas"):
        return function(*args, **kwargs)


def run_jobs(calls, *, total, n_jobs, progress, description, unit="it", leave=False) -> list:
    """[function(*args, **kwargs) for (function, args, kwargs) in `calls`] (`joblib.delayed`
    triples, an iterable consumed lazily), in order, each with one BLAS thread."""
    jobs = (delayed(_with_one_blas_thread)(f, args, kwargs) for f, args, kwargs in calls)
    results = Parallel(n_jobs=n_jobs, return_as="generator")(jobs)
    return list(
        tqdm(results, total=total, desc=description, unit=unit, disable=not progress, leave=leave)
    )
