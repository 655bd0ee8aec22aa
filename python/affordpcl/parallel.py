"""Where the package's parallel steps run: processes on this machine, or a Dask cluster.

Every parallel step (the views of a corpus, paper 1's evaluation runs, the
replacement evaluation's scenes) is a list of independent tasks, each carrying
its own seed, run by `run_tasks`. By default they run in joblib's processes on
this machine (`n_jobs`). Inside ``on_cluster(address)`` (on the command line
``--scheduler ADDRESS``), or with ``AFFORDPCL_SCHEDULER`` set, they run on the
Dask cluster whose scheduler is there, through joblib's Dask backend
(``dask.distributed``); the workers need affordpcl installed, as the client has.

Results do not depend on where they ran: tasks come back in their order, and
each runs with one BLAS / OpenMP thread (`threadpoolctl`), so that no floating-
point reduction depends on how many threads a worker happened to have. OpenBLAS
orders a product's sums by its thread count, and joblib gives each worker
cores // n_jobs threads while n_jobs=1 runs here with every core's: `evaluate
-j 1` and `-j 2` once differed in the last bit of some confidences. At n_jobs=1
this gives up BLAS's own threads, which did not pay here: on the shared 2-core
machine a JointSVM fit on 550 views and the prediction of 2000 took 0.59 s with
one thread and 1.50 s with two.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar

__all__ = [
    "SCHEDULER_ENV",
    "iter_tasks",
    "joblib_backend",
    "on_cluster",
    "run_tasks",
    "scheduler_address",
]

#: Environment variable naming the Dask scheduler to run on (e.g. tcp://10.0.0.5:8786).
SCHEDULER_ENV = "AFFORDPCL_SCHEDULER"
#: Seconds to wait for the scheduler before giving up with a clear error.
CONNECT_TIMEOUT = 20

_ADDRESS: ContextVar[str | None] = ContextVar("affordpcl_scheduler", default=None)


def scheduler_address() -> str | None:
    """The scheduler of the innermost `on_cluster`, else ``$AFFORDPCL_SCHEDULER``, else None
    (run on this machine)."""
    address = _ADDRESS.get()
    if address is None:
        address = os.environ.get(SCHEDULER_ENV, "").strip() or None
    return address


@contextmanager
def on_cluster(address: str | None):
    """Run the parallel steps inside the block on the Dask scheduler at `address`
    (``tcp://host:8786``, ``host:8786``); None leaves them where they were."""
    if address is None:
        yield
        return
    if not isinstance(address, str) or not address.strip():
        raise ValueError(f"scheduler address must be a non-empty string, got {address!r}")
    token = _ADDRESS.set(address.strip())
    try:
        yield
    finally:
        _ADDRESS.reset(token)


def run_tasks(tasks: Iterable, *, total: int, **options) -> list:
    """Results of `tasks` in their order, as a list: `iter_tasks` collected."""
    return list(iter_tasks(tasks, total=total, **options))


def iter_tasks(
    tasks: Iterable,
    *,
    total: int,
    n_jobs: int = 1,
    description: str = "",
    unit: str = "it",
    progress: bool = True,
    leave: bool = True,
) -> Iterator:
    """Results of `tasks` (joblib ``delayed`` calls, consumed lazily) one by one in their
    order, with a progress bar (kept when done if `leave`): in `n_jobs` local processes, or
    on the Dask cluster of `scheduler_address`. A caller that stores each result as it comes
    never holds them all twice."""
    from joblib import Parallel, delayed
    from tqdm.auto import tqdm

    tasks = (delayed(_one_thread)(call, args, kwargs) for call, args, kwargs in tasks)
    bar = dict(total=total, desc=description, unit=unit, disable=not progress, leave=leave)
    with joblib_backend() as remote:
        parallel = Parallel(n_jobs=-1 if remote else n_jobs, return_as="generator")
        yield from tqdm(parallel(tasks), **bar)


@contextmanager
def joblib_backend(local: str | None = None):
    """joblib's backend inside the block, for code that calls joblib itself (scikit-learn's
    ``n_jobs``): the Dask cluster of `scheduler_address` if there is one, else `local`
    (None: joblib's default). Yields whether the work goes to a cluster."""
    from joblib import parallel_config

    address = scheduler_address()
    if address is None:
        if local is None:
            yield False
            return
        with parallel_config(backend=local):
            yield False
        return
    with _client(address) as client, parallel_config(backend="dask", client=client):
        yield True


def _one_thread(call, args, kwargs):
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        return call(*args, **kwargs)


def _client(address: str):
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - the extra is part of the test install
        raise RuntimeError(
            "running on a Dask cluster needs dask and distributed: pip install 'affordpcl[cluster]'"
        ) from None
    try:
        return Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False)
    except (OSError, TimeoutError) as error:
        raise OSError(f"no Dask scheduler answers at {address}: {error}") from None
