"""`affordpcl plan --task TASK --scene CLOUD | --simulate SEED`: a task plan in a seen scene."""

from __future__ import annotations

from .._paths import cloud_suffix
from ._affordances import add_decision, decision_options
from ._common import add_common, add_pipeline, pipeline_kwargs, print_table, write_json
from ._learning import add_jobs

#: Objects drawn for a --simulate kitchen scene.
DEFAULT_OBJECTS = 5


def add_parser(verbs) -> None:
    plan = verbs.add_parser(
        "plan",
        help="plan a kitchen task, replacing the missing objects from a scene",
        description="Plan a kitchen task (e.g. cube-into-bowl) in a scene: the objects the "
        "task expects but does not know are looked for among the scene's objects "
        "(the replacement ranking of `affordpcl replace`, asked for what the "
        "plan's actions need of them), the accepted one stands in and the task is "
        "planned again. No accepted candidate: no plan, with the reason. Whatever "
        "the outcome, the exit code is 0; it is 2 only for bad input.",
    )
    plan.add_argument(
        "--task", required=True, help="built-in task name (an unknown name lists the valid ones)"
    )
    scene = plan.add_mutually_exclusive_group(required=True)
    scene.add_argument("--scene", metavar="CLOUD", help="cloud file: .pcd, .ply, .npy or .npz")
    scene.add_argument(
        "--simulate",
        type=int,
        metavar="SEED",
        help="render a simulated kitchen scene of this seed, with the task's "
        "expected kinds left out",
    )
    plan.add_argument(
        "--test-corpus",
        metavar="DIR",
        help="corpus directory the simulated scene's objects come from "
        "(default: the built-in corpus)",
    )
    plan.add_argument(
        "--objects",
        type=int,
        default=DEFAULT_OBJECTS,
        metavar="N",
        help="objects in the simulated scene (default %(default)s)",
    )
    plan.add_argument(
        "--known",
        metavar="NAME=KIND,...",
        help="objects the robot knows, by kind (default: each object the task "
        "names, of the kind of its name, e.g. cube=cube)",
    )
    add_decision(plan)
    add_common(plan)
    add_pipeline(plan)
    add_jobs(plan)  # used when 'builtin' must be trained first
    plan.set_defaults(run=run)


def _known(spec, task) -> dict:
    """NAME=KIND pairs of --known, or each named object of the task as the kind of its name."""
    if spec is None:
        return {name: name for name in task.objects}
    known = {}
    for item in (part.strip() for part in spec.split(",")):
        name, equals, kind = (word.strip() for word in item.partition("="))
        if not item or not equals or not name or not kind:
            raise ValueError(f"--known: expected NAME=KIND pairs separated by commas, got {item!r}")
        known[name] = kind
    return known


def _options(args) -> dict:
    return {"segment_kwargs": pipeline_kwargs(args), **decision_options(args)}


def _simulated(args, task):
    """(Cloud, scene description, {body: category}, flat body ids) of a kitchen scene."""
    from .. import Cloud
    from ..corpus import builtin_corpus, load_corpus
    from ..robot.kitchen import KitchenScene, kitchen_layout

    if args.objects < 1:
        raise ValueError(f"--objects must be >= 1, got {args.objects}")
    corpus = builtin_corpus(seed=0) if args.test_corpus is None else load_corpus(args.test_corpus)
    excluded = tuple(sorted(set(task.roles.values())))
    try:
        layout = kitchen_layout(
            corpus, n_objects=args.objects, seed=args.simulate, exclude_kinds=excluded
        )
    except RuntimeError as error:  # too few objects fit: the user's seed or corpus
        raise ValueError(f"--simulate {args.simulate}: {error}") from None
    with KitchenScene(layout) as scene:
        frame = scene.render(rng=args.simulate)
        bodies = {body: placement.category for body, placement in scene.kitchen.items()}
        described = {
            "source": "simulate",
            "seed": args.simulate,
            "corpus": args.test_corpus or "builtin",
            "excluded": list(excluded),
            "objects": [
                {"body": body, "object_id": placement.object_id, "category": placement.category}
                for body, placement in scene.kitchen.items()
            ],
            "camera_pose": scene.camera_pose().tolist(),
        }
    return Cloud(frame.points, frame.colors), described, bodies, frame.labels()


def _truth(candidate, bodies, labels) -> str:
    """The simulated object a segment is (IoU >= 0.5 with its pixels), or "-"."""
    import numpy as np

    ids, counts = np.unique(labels[candidate.indices], return_counts=True)
    if not len(ids) or ids[np.argmax(counts)] not in bodies:
        return "-"
    body = ids[np.argmax(counts)]
    overlap, size = counts.max(), np.count_nonzero(labels == body)
    return bodies[int(body)] if overlap / (len(candidate.indices) + size - overlap) >= 0.5 else "-"


def _print_replacements(plan, bodies, labels) -> None:
    for role, found in plan.replacements.items():
        kind = plan.task.roles[role]
        print(
            f"?{role} ({kind}) is missing: the plan needs {', '.join(plan.needs[role])} of it; "
            f"{len(found.candidates)} candidates"
        )
        header = ["rank", "object", "S", "accept", "reason"] + (["truth"] if bodies else [])
        rows = [
            [
                str(rank),
                str(c.object),
                f"{c.similarity:+.2f}",
                "yes" if c.accept else "no",
                c.reason,
            ]
            + ([_truth(c, bodies, labels)] if bodies else [])
            for rank, c in enumerate(found.candidates, 1)
        ]
        if rows:
            print_table(header, rows)
        chosen = plan.stand_in(role)
        print(
            f"decision: {chosen.name} (segment {chosen.segment}, S {chosen.similarity:.2f}) "
            f"stands in for the {kind}"
            if chosen
            else f"decision: no replacement for the {kind}"
        )


def run(args) -> int:
    if args.scene is not None:
        cloud_suffix(args.scene)  # a refused file is told before the imports
    from .. import load_cloud
    from ..affordance_model import load_affordance_model
    from ..memory import load_memory
    from ..planning import get_task, plan_in_scene

    task = get_task(args.task)  # an unknown name ends here, before any work
    known = _known(args.known, task)
    memory = load_memory(args.memory) if args.memory else None
    if args.test_corpus is not None and args.simulate is None:
        raise ValueError("--test-corpus goes with --simulate")
    if args.simulate is not None:
        cloud, scene, bodies, labels = _simulated(args, task)
        print(
            f"scene: simulated kitchen, seed {args.simulate} ({scene['corpus']} corpus, "
            f"{', '.join(scene['excluded'])} left out): {', '.join(bodies.values())}"
        )
    else:
        cloud, scene, bodies, labels = (
            load_cloud(args.scene),
            {"source": "cloud", "path": args.scene},
            {},
            None,
        )
        print(f"scene: {args.scene}")
    print(
        f"task {task.name}: {task.description}; known: "
        + (", ".join(f"{name} ({kind})" for name, kind in known.items()) or "nothing")
    )
    model = load_affordance_model(args.model, n_jobs=args.jobs, progress=not args.no_progress)
    plan = plan_in_scene(
        task, cloud, model=model, memory=memory, known=known, replace_options=_options(args)
    )
    _print_replacements(plan, bodies, labels)
    print(f"status: {plan.status}" + (f": {plan.reason}" if plan.reason else ""))
    for number, step in enumerate(plan.steps, 1):
        print(f"  {number}. {step}")
    if args.json:
        payload = plan.to_json()
        if bodies:
            scene["truth"] = {
                str(c.object): _truth(c, bodies, labels)
                for found in plan.replacements.values()
                for c in found.candidates
            }
        write_json(args.json, {**payload, "model": args.model, "scene": scene})
    return 0
