"""`affordpcl evaluate-replacement --test-corpus DIR`: how well the replacement job chooses."""

from __future__ import annotations

from ._common import add_common, print_table, write_json
from ._learning import add_jobs, check_positive


def add_parser(verbs) -> None:
    evaluate = verbs.add_parser(
        "evaluate-replacement",
        help="the replacement job on seeded kitchen scenes",
        description="Build seeded kitchen scenes from the test corpus with the expected kind "
        "missing (container: pour_into + drop_into instead of a bowl; pourer: "
        "pour_from; stirrer: stir_with; cutter: cut_with), choose a replacement in "
        "each and judge it by the simulator's ground truth.",
    )
    evaluate.add_argument(
        "--test-corpus",
        required=True,
        metavar="DIR",
        help="corpus directory whose metric-scale objects fill the scenes",
    )
    evaluate.add_argument(
        "--model",
        default="builtin",
        help="model file, or 'builtin' (default: trained on the built-in corpus only)",
    )
    evaluate.add_argument(
        "--scenes", type=int, default=20, metavar="N", help="scenes per need (default %(default)s)"
    )
    evaluate.add_argument(
        "--objects",
        type=int,
        default=5,
        metavar="K",
        help="objects per scene (default %(default)s)",
    )
    evaluate.add_argument(
        "--execute",
        action="store_true",
        help="also run the robot's task with each choice on the simulated Panda (container: "
        "put the cube into it; stirrer: stir with it in the scene's bowl or pot)",
    )
    evaluate.add_argument("--plots", metavar="DIR", help="write the ROC of S as a PNG into DIR")
    add_jobs(evaluate)
    add_common(evaluate)
    evaluate.set_defaults(run=run)


def _cell(value) -> str:
    return "-" if value is None else f"{value:.2f}"


def run(args) -> int:
    from ..corpus import load_corpus
    from ..evaluate.replacement import evaluate_replacement

    check_positive(args, "scenes", "objects")
    corpus = load_corpus(args.test_corpus)
    result = evaluate_replacement(
        corpus,
        model=args.model,
        scenes=args.scenes,
        seed=args.seed,
        n_objects=args.objects,
        execute=args.execute,
        n_jobs=args.jobs,
        progress=not args.no_progress,
    )
    payload = result.to_json()
    keys = (
        "top1_valid",
        "accept_precision",
        "accept_recall",
        "no_choice_correct",
        "execution_success",
        "similarity_auc",
    )
    rows = [
        [name, *(_cell(metrics[k]) for k in keys), str(metrics["n_scenes"])]
        for name, metrics in payload["needs"].items()
    ]
    rows.append(
        ["mean", *(_cell(payload.get(k)) for k in keys[:-1]), _cell(payload["similarity_auc"]), ""]
    )
    print_table(
        [
            "need",
            "top-1 valid",
            "accept precision",
            "accept recall",
            "no choice ok",
            "executed",
            "AUC of S",
            "scenes",
        ],
        rows,
    )
    if args.plots:
        import os

        from ..evaluate.plots import plot_replacement_roc

        os.makedirs(args.plots, exist_ok=True)
        path = os.path.join(args.plots, "replacement_roc.png")
        plot_replacement_roc(path, result)
        print(f"wrote {path}")
    if args.json:
        write_json(args.json, payload)
    return 0
