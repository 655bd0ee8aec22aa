"""Options and steps shared by the learning verbs (train, evaluate, demo): corpora and views."""

from __future__ import annotations

import argparse
import os

from ..choices import BUILTIN, DEFAULT_DESCRIPTOR, DESCRIPTOR_KINDS


def jobs(text: str) -> int:
    """-j N as the number of worker processes: -1 is every core this process may run on, and
    more than that is capped at it (each worker holds its own copy of the data, so 1000
    workers on a few cores would only exhaust the memory)."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number, got '{text}'") from None
    if n == 0 or n < -1:
        raise argparse.ArgumentTypeError(f"must be >= 1 or -1 (all cores), got {n}")
    affinity = getattr(os, "sched_getaffinity", None)  # Linux; elsewhere every core
    cores = (len(affinity(0)) if affinity else os.cpu_count()) or 1
    return cores if n == -1 else min(n, cores)


def add_jobs(parser) -> None:
    parser.add_argument(
        "-j",
        "--jobs",
        type=jobs,
        default=1,
        metavar="N",
        help="parallel jobs (joblib; -1: all cores; at most the cores available; default 1)",
    )
    parser.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run the parallel steps on the Dask cluster of this scheduler (tcp://host:8786; "
        "default $AFFORDPCL_SCHEDULER, else this machine's processes: --jobs)",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")


def add_views(parser) -> None:
    parser.add_argument(
        "--views-per-object",
        type=int,
        default=15,
        metavar="N",
        help="rendered views per object (default %(default)s)",
    )
    parser.add_argument(
        "--descriptor",
        choices=tuple(DESCRIPTOR_KINDS),
        default=DEFAULT_DESCRIPTOR,
        help="shape descriptor: the texlet relation histogram split by pair "
        "convexity (relations_convexity), paper 1's plain one (relations) "
        "or PCL's ESF (default %(default)s)",
    )
    parser.add_argument(
        "--objects-per-family",
        type=int,
        default=None,
        metavar="N",
        help="size of the built-in corpus: objects per family (default: the built-in corpus's own)",
    )
    parser.add_argument(
        "--cache-dir",
        default=None,
        metavar="DIR",
        help="descriptor and model cache (default $AFFORDPCL_CACHE or ~/.cache/affordpcl)",
    )


def add_hyper_parameters(parser) -> None:
    parser.add_argument(
        "--degree",
        type=float,
        help="JointSVM polynomial kernel degree (give "
        "--degree, --coef0 and --nu together; "
        "default: see the verb's description)",
    )
    parser.add_argument("--coef0", type=float, help="JointSVM polynomial kernel offset")
    parser.add_argument("--nu", type=float, help="JointSVM one-class nu in (0, 1) (regularisation)")
    parser.add_argument(
        "--calibration",
        choices=("scalar", "per_affordance"),
        help="JointSVM confidence calibration (P1 eq. 3: one gamma, mu, or one "
        "per affordance); with --degree, --coef0 and --nu, default scalar",
    )


def hyper_parameters(args) -> dict:
    """{degree, coef0, nu[, calibration]} given on the command line, or {} when none is given."""
    given = {k: getattr(args, k) for k in ("degree", "coef0", "nu") if getattr(args, k) is not None}
    if given and len(given) < 3:
        raise ValueError("give all of --degree, --coef0 and --nu, or none")
    if args.calibration is not None:
        if not given:
            raise ValueError("--calibration goes with --degree, --coef0 and --nu")
        given["calibration"] = args.calibration
    return given


def check_positive(args, *names) -> None:
    for name in names:
        value = getattr(args, name)
        if value is not None and value < 1:
            raise ValueError(f"--{name.replace('_', '-')} must be >= 1, got {value}")


def load_corpora(specs, args) -> dict:
    """{scenario name: Corpus} of corpus directories or `builtin`, names made unique."""
    from ..corpus import load_corpus

    corpora = {}
    for spec in specs:
        if spec == BUILTIN:
            from ..corpus import builtin_corpus

            kwargs = (
                {}
                if args.objects_per_family is None
                else {"objects_per_family": args.objects_per_family}
            )
            corpus, name = builtin_corpus(seed=args.seed, **kwargs), BUILTIN
        else:
            corpus = load_corpus(spec)
            name = os.path.basename(os.path.normpath(spec)) or spec
        unique, k = name, 2
        while unique in corpora:
            unique, k = f"{name}-{k}", k + 1
        corpora[unique] = corpus
    return corpora


def corpus_views(corpus, args, *, mode: str, unseen: str = "raise"):
    """The views of one corpus with the command's view options (a `corpus_views` mode)."""
    from ..corpus.views import ViewParams
    from ..corpus.views import corpus_views as render

    params = ViewParams(n_views=args.views_per_object, descriptor=args.descriptor)
    return render(
        corpus,
        params=params,
        mode=mode,
        seed=args.seed,
        n_jobs=args.jobs,
        cache_dir=args.cache_dir,
        progress=not args.no_progress,
        unseen=unseen,
    )
