"""`affordpcl evaluate`: paper 1's evaluation (Tables 2-4, Fig. 3) on objects never trained on."""

from __future__ import annotations

from ._common import add_common, write_json
from ._learning import (
    add_hyper_parameters,
    add_jobs,
    add_views,
    check_positive,
    corpus_views,
    hyper_parameters,
    load_corpora,
)

ESTIMATORS = ("jointsvm", "svc", "knn", "forest")


def add_parser(verbs) -> None:
    evaluate = verbs.add_parser(
        "evaluate",
        help="similarity tables and ROC/AUC on objects never trained on",
        description="Train on balanced draws from the training corpora (each separately and, with "
        "several, merged), predict the test corpus's objects seen in kitchen scenes through "
        "the default pipeline, as predict sees them, and print paper 1's tables. Without "
        "--test-corpus: leave-one-object-out on the training corpora. JointSVM hyper-parameters "
        "default to the JointSVM's own defaults, those of the built-in model.",
    )
    evaluate.add_argument(
        "--train-corpus",
        nargs="+",
        action="extend",
        default=None,
        metavar="DIR",
        help="training corpora (directories or 'builtin'; default builtin)",
    )
    evaluate.add_argument("--test-corpus", metavar="DIR", help="test corpus directory")
    evaluate.add_argument(
        "--test-views",
        choices=("kitchen", "single"),
        default="kitchen",
        help="how the test objects are seen: in kitchen scenes of several objects of the test "
        "corpus through the default pipeline, as predict sees them (kitchen, default), or "
        "alone on a table through the scene views' pipeline (single, the recorded tables "
        "before 2026-12-18)",
    )
    evaluate.add_argument(
        "--runs", type=int, default=20, help="balanced training draws (default %(default)s)"
    )
    evaluate.add_argument(
        "--per-affordance",
        type=int,
        default=50,
        metavar="N",
        help="views drawn per affordance in each run (default %(default)s)",
    )
    evaluate.add_argument(
        "--negative-rate",
        choices=("fdr", "fallout"),
        default="fdr",
        help="S's negative rate: false-discovery (default, reproduces paper 1's "
        "tables) or fall-out (the paper's words)",
    )
    evaluate.add_argument(
        "--test-leave-one-out",
        action="store_true",
        help="also the scenario trained on the test corpus itself, leaving each "
        "object out (paper 1's 'Kitchen set' column)",
    )
    evaluate.add_argument(
        "--estimator",
        choices=ESTIMATORS,
        default="jointsvm",
        help="learner (default jointsvm; the others are baselines)",
    )
    evaluate.add_argument(
        "--min-confidence",
        type=float,
        default=None,
        metavar="P",
        help="scores below P count as not predicted (default 0 for jointsvm, "
        "which predicts zeros itself; 0.5 for the baselines, whose "
        "probabilities are never 0)",
    )
    evaluate.add_argument("--plots", metavar="DIR", help="write ROC and confusion PNGs into DIR")
    add_hyper_parameters(evaluate)
    add_views(evaluate)
    add_jobs(evaluate)
    add_common(evaluate)
    evaluate.set_defaults(run=run)


def make_estimator(name: str, seed: int, params: dict):
    """The learner called `name`, unfitted (baselines from affordpcl.learn.baselines).

    params : JointSVM hyper-parameters; {} gives its defaults (the built-in model's).
    """
    from ..learn import JointSVM
    from ..learn.baselines import KNeighborsBaseline, PolySVCBaseline, RandomForestBaseline

    if params and name != "jointsvm":
        raise ValueError("--degree, --coef0, --nu and --calibration are JointSVM parameters")
    return {
        "jointsvm": lambda: JointSVM(**params),
        "svc": PolySVCBaseline,
        "knn": KNeighborsBaseline,
        "forest": lambda: RandomForestBaseline(random_state=seed),
    }[name]()


def primary_scenario(results: dict, train_names: list) -> str:
    """The scenario trained on all training corpora: the merged one when there are several."""
    merged = "+".join(train_names)
    return merged if merged in results else train_names[-1]


def _without_test_objects(train_corpora: dict, test_corpora) -> dict:
    """The training corpora without any object that is also a test object (same mesh)."""
    from ..corpus.overlap import drop_shared_objects

    kept = {}
    for name, corpus in train_corpora.items():
        kept[name], dropped = drop_shared_objects(corpus, test_corpora)
        if dropped:
            print(
                f"{name}: left out {len(dropped)} objects that are also test objects "
                f"({', '.join(dropped)})"
            )
        if not kept[name].objects:
            raise ValueError(f"every object of training corpus '{name}' is a test object")
    return kept


def run(args) -> int:
    from ..evaluate import compare_training_sets
    from ..evaluate.tables import all_tables

    min_confidence = _check_arguments(args)
    estimator = make_estimator(args.estimator, args.seed, hyper_parameters(args))
    train_corpora, test_corpus = _corpora(args)
    train = {name: corpus_views(c, args, mode="sphere") for name, c in train_corpora.items()}
    # A test object the scene pipeline never finds (a thin blade lying flat in the table's
    # plane band) is what a robot would miss too: the result scores it as nothing predicted.
    test = (
        None
        if test_corpus is None
        else corpus_views(
            test_corpus,
            args,
            mode="kitchen" if args.test_views == "kitchen" else "scene",
            unseen="skip",
        )
    )
    results = compare_training_sets(
        train,
        test,
        test_leave_one_out=args.test_leave_one_out,
        estimator=estimator,
        min_confidence=min_confidence,
        runs=args.runs,
        per_affordance=args.per_affordance,
        seed=args.seed,
        negative_rate=args.negative_rate,
        n_jobs=args.jobs,
        progress=not args.no_progress,
    )
    print(all_tables(results))
    primary = primary_scenario(results, list(train_corpora))
    best = results[primary]
    if best.unseen:
        print(
            f"not found by the scene pipeline in any view, counted as S = 0 (nothing "
            f"predicted): {', '.join(best.unseen)}"
        )
    print(_summary(primary, best))
    tested = (
        test_corpus
        if test_corpus is not None
        else next(iter(train_corpora.values()))
        if len(train_corpora) == 1
        else None
    )
    metric = _metric_scale_part(best, tested)
    if metric is not None:
        print(_summary(f"{primary}, metric-scale test objects only", metric))
    if args.plots:
        from ..evaluate.plots import write_plots

        paths = write_plots(
            args.plots, results if metric is None else {**results, metric.name: metric}
        )
        print(f"wrote {len(paths)} figures into {args.plots}")
    if args.json:
        write_json(
            args.json, _payload(args, results, primary, list(train_corpora), min_confidence, metric)
        )
    return 0


def _check_arguments(args) -> float:
    """The minimum confidence to count a score as predicted; ValueError for bad options."""
    check_positive(args, "runs", "per_affordance", "views_per_object", "objects_per_family")
    if args.min_confidence is not None and not 0 <= args.min_confidence < 1:
        raise ValueError(f"--min-confidence must be in [0, 1), got {args.min_confidence}")
    if args.test_leave_one_out and not args.test_corpus:
        raise ValueError("--test-leave-one-out needs --test-corpus")
    if args.min_confidence is not None:
        return args.min_confidence
    return 0.0 if args.estimator == "jointsvm" else 0.5


def _corpora(args) -> tuple:
    """({name: training corpus}, test corpus or None), training objects that are also test
    objects left out."""
    from ..choices import BUILTIN

    train_corpora = load_corpora(args.train_corpus or [BUILTIN], args)
    if not args.test_corpus:
        return train_corpora, None
    test_corpus = next(iter(load_corpora([args.test_corpus], args).values()))
    return _without_test_objects(train_corpora, [test_corpus]), test_corpus


def _payload(args, results, primary, train_names, min_confidence, metric) -> dict:
    """The JSON of `affordpcl evaluate`: the primary scenario's result, with every scenario's."""
    payload = {
        **results[primary].to_json(),
        "primary": primary,
        "train_corpora": train_names,
        "test_corpus": args.test_corpus,
        "estimator": args.estimator,
        "min_confidence": min_confidence,
        "descriptor": args.descriptor,
        "views_per_object": args.views_per_object,
        "scenarios": {n: r.to_json() for n, r in results.items()},
    }
    if metric is not None:
        payload["metric_scale_objects"] = metric.to_json()
    return payload


def _summary(name: str, result) -> str:
    import numpy as np

    categories = result.category_similarity
    return (
        f"{name}: mean object similarity {result.mean_similarity:.3f} (mean over "
        f"{len(categories)} categories {np.mean(list(categories.values())):.3f}), ROC AUC "
        f"{result.roc.auc_mean:.3f} +- {result.roc.auc_sd:.3f} (pooled), "
        f"{result.affordance_auc_mean:.3f} (mean per affordance of the presence scores; "
        f"{result.affordance_confidence_auc_mean:.3f} of the confidences), expected "
        f"calibration error {result.calibration.ece:.3f}"
    )


def _metric_scale_part(result, corpus):
    """The result restricted to the tested corpus's objects at metric scale, or None when
    every object is (or none is). Meshes marked "metric_scale": false keep their file's size,
    which can be far from the real object's (the shared corpus's KIT scans are 4-5 cm
    miniatures), and views of a miniature hold few points and texlets: the two parts are worth
    reading apart."""
    if corpus is None:
        return None
    metric = {o.id for o in corpus if o.metric_scale}
    if not metric or len(metric) == len(corpus.objects):
        return None
    return result.subset(metric, name=f"{result.name} (metric scale)")
