"""`affordpcl demo`: the main job on the built-in default, a kitchen scene without its bowl."""

from __future__ import annotations

import time

from ..choices import KITCHEN_TASK as TASK
from ._affordances import add_decision, decision_options
from ._common import add_common, add_pipeline, pipeline_kwargs, print_table, write_json
from ._learning import add_jobs


def add_parser(verbs) -> None:
    demo = verbs.add_parser(
        "demo",
        help="the main job on the built-in default: replace the missing bowl",
        description="Render a simulated kitchen scene of built-in objects the model never saw, "
        "with no bowl; rank the objects as replacements for the bowl the plan "
        f"'{TASK}' needs, plan with the chosen one, execute the plan on the "
        "simulated Panda and write one picture of it all.",
    )
    demo.add_argument(
        "--png", default="affordpcl-demo.png", help="figure path (default %(default)s)"
    )
    demo.add_argument(
        "--objects",
        type=int,
        default=5,
        metavar="N",
        help="objects on the table (default %(default)s)",
    )
    demo.add_argument("--no-execute", action="store_true", help="plan only, do not run the robot")
    demo.add_argument(
        "--cache-dir",
        default=None,
        metavar="DIR",
        help="where the built-in model is cached (default $AFFORDPCL_CACHE or ~/.cache/affordpcl)",
    )
    add_decision(demo)
    add_common(demo)
    add_pipeline(demo)
    add_jobs(demo)
    demo.set_defaults(run=run)


def _model(args):
    from ..affordance_model import load_affordance_model

    start = time.perf_counter()
    model = load_affordance_model(
        args.model, cache_dir=args.cache_dir, n_jobs=args.jobs, progress=not args.no_progress
    )
    how = (
        f"loaded from {model.path}"
        if model.cached
        else f"trained on {model.training['n_views']} views of {model.training['n_objects']} "
        f"built-in objects in {time.perf_counter() - start:.0f} s, cached in {model.path}"
    )
    print(f"affordance model: {how}")
    return model


def _print_candidates(replacement, truth) -> None:
    rows = [
        [
            str(rank),
            str(c.object),
            truth.get(c.object, "-"),
            f"{c.similarity:+.2f}",
            "yes" if c.accept else "no",
            c.reason,
        ]
        for rank, c in enumerate(replacement.candidates, 1)
    ]
    print_table(["rank", "segment", "truth", "S", "accept", "reason"], rows)


def run(args) -> int:
    from ..kitchen_job import run_kitchen_job

    if args.objects < 1:
        raise ValueError(f"--objects must be >= 1, got {args.objects}")
    model = _model(args)
    print(
        f"kitchen scene (seed {args.seed}): {args.objects} built-in objects the model never "
        f"saw, no bowl; task '{TASK}'"
    )
    outcome = run_kitchen_job(
        model,
        seed=args.seed,
        n_objects=args.objects,
        execute=not args.no_execute,
        png=args.png,
        replace_options={"segment_kwargs": pipeline_kwargs(args), **decision_options(args)},
    )
    print(f"on the table: {', '.join(outcome.on_table)}")
    replacement = outcome.plan.replacement
    if replacement is not None:
        print(f"replacing the bowl (needs {', '.join(replacement.needs)}):")
        _print_candidates(replacement, outcome.truth)
    print(
        f"plan: {outcome.plan.status}"
        + (f" ({outcome.plan.reason})" if outcome.plan.reason else "")
    )
    for k, step in enumerate(outcome.plan.steps, 1):
        print(f"  {k}. {step}")
    if outcome.execution is not None:
        verdict = (
            "the cube rests in the chosen container"
            if outcome.success
            else "the cube is not in the chosen container"
        )
        print(f"executed on the simulated Panda: {verdict} (simulator's ground truth)")
    print(f"wrote {args.png} ({outcome.seconds:.1f} s)")
    if args.json:
        write_json(args.json, outcome.to_json())
    return 0
