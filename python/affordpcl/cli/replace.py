"""`affordpcl replace CLOUD --needs ... | --missing KIND`: which object replaces a missing one."""

from __future__ import annotations

from .._paths import cloud_suffix
from ._affordances import add_decision, decision_options
from ._common import add_common, add_pipeline, pipeline_kwargs, print_table, write_json
from ._learning import add_jobs


def add_parser(verbs) -> None:
    replace = verbs.add_parser(
        "replace",
        help="the object of a cloud that replaces a missing one",
        description="Segment the cloud, predict each object's affordances and rank the objects "
        "as replacements for what a plan needs (paper 1's similarity S, eq. 7), "
        "with an accept/reject decision and its reason.",
    )
    replace.add_argument("cloud", help="cloud file: .pcd, .ply, .npy or .npz")
    needs = replace.add_mutually_exclusive_group(required=True)
    needs.add_argument(
        "--needs",
        metavar="AFF,AFF,...",
        help="the affordances the plan needs, e.g. pour_into,drop_into",
    )
    needs.add_argument(
        "--missing",
        metavar="KIND",
        help="the missing object's kind, whose affordances the memory holds",
    )
    replace.add_argument(
        "--png", metavar="PATH", help="write the figure: scene, ranked candidates, affordance bars"
    )
    add_decision(replace)
    add_common(replace)
    add_pipeline(replace)
    add_jobs(replace)  # used when 'builtin' must be trained first
    replace.set_defaults(run=run)


def _needs(args):
    """The --needs set, or the --missing kind's name; the memory (None: the built-in one)."""
    from ..memory import load_memory

    if args.memory and args.missing is None:
        raise ValueError("--memory goes with --missing")
    if args.missing is not None:
        return args.missing, load_memory(args.memory) if args.memory else None
    return {name.strip() for name in args.needs.split(",") if name.strip()}, None


def run(args) -> int:
    cloud_suffix(args.cloud)  # a refused file is told before the imports
    from .. import load_cloud
    from ..affordance_model import load_affordance_model
    from ..replacement import find_replacements

    needs, memory = _needs(args)
    cloud = load_cloud(args.cloud)
    model = load_affordance_model(args.model, n_jobs=args.jobs, progress=not args.no_progress)
    result = find_replacements(
        cloud,
        needs,
        model=model,
        memory=memory,
        segment_kwargs=pipeline_kwargs(args),
        **decision_options(args),
    )
    print(
        f"{args.cloud}: {len(result.candidates)} objects; needed: {', '.join(result.needs)}"
        + (f" (a {result.kind})" if result.kind else "")
    )
    rows = [
        [
            str(rank),
            str(c.object),
            str(len(c.indices)),
            " ".join(f"{v:+.3f}" for v in c.centroid),
            f"{c.similarity:+.2f}",
            "yes" if c.accept else "no",
            c.reason,
        ]
        for rank, c in enumerate(result.candidates, 1)
    ]
    print_table(["rank", "object", "points", "centroid (m)", "S", "accept", "reason"], rows)
    choice = result.choice
    print(
        f"replacement: object {choice.object} (S {choice.similarity:.2f})"
        if choice
        else "no replacement: no object is accepted"
    )
    if args.png:
        from ..viz import plot_replacement

        plot_replacement(
            args.png,
            result,
            shape=cloud.shape if cloud.organized else None,
            rgb=cloud.colors if cloud.organized else None,
            points=cloud.flat_points(),
        )
        print(f"wrote {args.png}")
    if args.json:
        write_json(args.json, {"cloud": args.cloud, "model": args.model, **result.to_json()})
    return 0
