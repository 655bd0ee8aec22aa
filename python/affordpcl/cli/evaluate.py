"""`affordpcl evaluate`: paper 1's evaluation (Tables 2-4, Fig. 3) on objects never trained on."""
from __future__ import annotations

import numpy as np

from ..models import BUILTIN_PARAMS
from ._common import add_common, write_json
from ._learning import add_hyper_parameters, add_jobs, add_views, check_positive, corpus_views, \
    hyper_parameters, load_corpora

ESTIMATORS = ("jointsvm", "svc", "knn", "forest")
_BUILTIN = ", ".join(f"{k} {v}" for k, v in BUILTIN_PARAMS.items())


def add_parser(verbs) -> None:
    evaluate = verbs.add_parser(
        "evaluate", help="similarity tables and ROC/AUC on objects never trained on",
        description="Train on balanced draws from the training corpora (each separately and, with "
                    "several, merged), predict the test corpus's objects seen on a table through "
                    "the whole scene pipeline, and print paper 1's tables. Without --test-corpus: "
                    "leave-one-object-out on the training corpora. JointSVM hyper-parameters "
                    f"default to the built-in model's ({_BUILTIN}).")
    evaluate.add_argument("--train-corpus", nargs="+", action="extend", default=None,
                          metavar="DIR",
                          help="training corpora (directories or 'builtin'; default builtin)")
    evaluate.add_argument("--test-corpus", metavar="DIR", help="test corpus directory")
    evaluate.add_argument("--runs", type=int, default=20,
                          help="balanced training draws (default %(default)s)")
    evaluate.add_argument("--per-affordance", type=int, default=50, metavar="N",
                          help="views drawn per affordance in each run (default %(default)s)")
    evaluate.add_argument("--negative-rate", choices=("fdr", "fallout"), default="fdr",
                          help="S's negative rate: false-discovery (default, reproduces paper 1's "
                               "tables) or fall-out (the paper's words)")
    evaluate.add_argument("--test-leave-one-out", action="store_true",
                          help="also the scenario trained on the test corpus itself, leaving each "
                               "object out (paper 1's 'Kitchen set' column)")
    evaluate.add_argument("--estimator", choices=ESTIMATORS, default="jointsvm",
                          help="learner (default jointsvm; the others are baselines)")
    evaluate.add_argument("--min-confidence", type=float, default=None, metavar="P",
                          help="scores below P count as not predicted (default 0 for jointsvm, "
                               "which predicts zeros itself; 0.5 for the baselines, whose "
                               "probabilities are never 0)")
    evaluate.add_argument("--plots", metavar="DIR", help="write ROC and confusion PNGs into DIR")
    add_hyper_parameters(evaluate)
    add_views(evaluate)
    add_jobs(evaluate)
    add_common(evaluate)
    evaluate.set_defaults(run=run)


def make_estimator(name: str, seed: int, params: dict):
    """The learner called `name`, unfitted (baselines from affordpcl.learn.baselines).

    params : JointSVM hyper-parameters; {} gives the built-in model's (selected by grouped
        cross-validation on the built-in corpus).
    """
    from ..learn import JointSVM
    from ..learn.baselines import KNeighborsBaseline, PolySVCBaseline, RandomForestBaseline

    if params and name != "jointsvm":
        raise ValueError("--degree, --coef0, --nu and --calibration are JointSVM parameters")
    return {"jointsvm": lambda: JointSVM(**(params or BUILTIN_PARAMS)), "svc": PolySVCBaseline,
            "knn": KNeighborsBaseline,
            "forest": lambda: RandomForestBaseline(random_state=seed)}[name]()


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
            print(f"{name}: left out {len(dropped)} objects that are also test objects "
                  f"({', '.join(dropped)})")
        if not kept[name].objects:
            raise ValueError(f"every object of training corpus '{name}' is a test object")
    return kept


def run(args) -> int:
    from ..evaluate import compare_training_sets
    from ..evaluate.tables import all_tables
    from ..models import BUILTIN

    check_positive(args, "runs", "per_affordance", "views_per_object", "objects_per_family")
    if args.min_confidence is not None and not 0 <= args.min_confidence < 1:
        raise ValueError(f"--min-confidence must be in [0, 1), got {args.min_confidence}")
    if args.test_leave_one_out and not args.test_corpus:
        raise ValueError("--test-leave-one-out needs --test-corpus")
    estimator = make_estimator(args.estimator, args.seed, hyper_parameters(args))
    min_confidence = args.min_confidence if args.min_confidence is not None else \
        0.0 if args.estimator == "jointsvm" else 0.5
    train_corpora = load_corpora(args.train_corpus or [BUILTIN], args)
    test_corpus = load_corpora([args.test_corpus], args) if args.test_corpus else {}
    if test_corpus:
        train_corpora = _without_test_objects(train_corpora, test_corpus.values())
    train = {name: corpus_views(c, args, mode="sphere") for name, c in train_corpora.items()}
    # A test object the scene pipeline never finds (a thin blade lying flat in the table's
    # plane band) is what a robot would miss too: scored as nothing predicted, not an error.
    test = corpus_views(next(iter(test_corpus.values())), args, mode="scene", unseen="skip") \
        if test_corpus else None
    unseen = test.meta["unseen"] if test is not None else []
    results = compare_training_sets(
        train, test, test_leave_one_out=args.test_leave_one_out,
        estimator=estimator, min_confidence=min_confidence, runs=args.runs,
        per_affordance=args.per_affordance, seed=args.seed, negative_rate=args.negative_rate,
        n_jobs=args.jobs, progress=not args.no_progress)
    print(all_tables(results))
    primary = primary_scenario(results, list(train_corpora))
    best = results[primary]
    if unseen:
        print(f"not found by the scene pipeline in any view, counted as S = 0 (nothing "
              f"predicted): {', '.join(unseen)}")
    print(_summary(primary, best, unseen))
    tested = next(iter(test_corpus.values())) if test_corpus else \
        next(iter(train_corpora.values())) if len(train_corpora) == 1 else None
    metric = _metric_scale_part(best, tested, unseen)
    if metric is not None:
        print(_summary(f"{primary}, metric-scale test objects only", *metric))
    if args.plots:
        from ..evaluate.plots import write_plots

        paths = write_plots(args.plots, results if metric is None else
                            {**results, metric[0].name: metric[0]})
        print(f"wrote {len(paths)} figures into {args.plots}")
    if args.json:
        payload = {**_json_with_unseen(best, unseen), "primary": primary,
                   "train_corpora": list(train_corpora), "test_corpus": args.test_corpus,
                   "estimator": args.estimator, "min_confidence": min_confidence,
                   "descriptor": args.descriptor,
                   "views_per_object": args.views_per_object,
                   "scenarios": {n: _json_with_unseen(r, unseen) for n, r in results.items()}}
        if metric is not None:
            payload["metric_scale_objects"] = _json_with_unseen(*metric)
        write_json(args.json, payload)
    return 0


def _summary(name: str, result, unseen) -> str:
    categories = result.category_similarity
    return (f"{name}: mean object similarity {_with_unseen(result, unseen):.3f} (mean over "
            f"{len(categories)} categories {np.mean(list(categories.values())):.3f}), ROC AUC "
            f"{result.roc.auc_mean:.3f} +- {result.roc.auc_sd:.3f} (pooled), "
            f"{result.affordance_auc_mean:.3f} (mean per affordance of the presence scores; "
            f"{result.affordance_confidence_auc_mean:.3f} of the confidences)")


def _metric_scale_part(result, corpus, unseen):
    """(result, unseen) restricted to the tested corpus's objects at metric scale, or None when
    every object is (or none is). Meshes marked "metric_scale": false keep their file's size,
    which can be far from the real object's (the shared corpus's KIT scans are 4-5 cm
    miniatures), and views of a miniature hold few points and texlets: the two parts are worth
    reading apart."""
    if corpus is None:
        return None
    metric = {o.id for o in corpus if o.metric_scale}
    if not metric or len(metric) == len(corpus.objects):
        return None
    return (result.subset(metric, name=f"{result.name} (metric scale)"),
            [u for u in unseen if u in metric])


def _with_unseen(result, unseen) -> float:
    """Mean object similarity over every test object, the unseen ones at S = 0."""
    scores = list(result.object_similarity.values())
    return float(np.sum(scores) / (len(scores) + len(unseen)))


def _json_with_unseen(result, unseen) -> dict:
    """The result's JSON with the unseen test objects in `objects` (S = 0, no confidence)."""
    payload = result.to_json()
    if result.protocol == "train_test" and unseen:
        for object_id in unseen:
            payload["objects"][object_id] = {
                "similarity": 0.0, "n_views": 0, "found": False,
                "confidence": dict.fromkeys(result.affordances, 0.0)}
        payload["mean_similarity_found"] = payload["mean_similarity"]
        payload["mean_similarity"] = _with_unseen(result, unseen)
    payload["unseen_objects"] = list(unseen) if result.protocol == "train_test" else []
    return payload
