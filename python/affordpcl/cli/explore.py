"""`affordpcl explore --scenario NAME --interactions N --out LOG`: a robot exploration run."""

from __future__ import annotations

from ._common import add_common, print_table, write_json
from ._learning import add_jobs

_SUMMARY_EFFECTS = ("distance", "gripper_dist", "force")


# Listed here, not imported from affordpcl.sim, so that building the parser does not
# import pybullet (and print its banner) for every verb; run() checks the name.
_SCENARIO_NAMES = "objects, grasp, acquisition, maintenance, loss"
_STRATEGIES = ("random", "informed")


def add_parser(verbs) -> None:
    explore = verbs.add_parser(
        "explore",
        help="let the simulated robot interact with objects and log the effects",
        description="Run a Franka Panda in pybullet on one of paper 2's scenarios: it chooses "
        "objects and actions, acts, perceives the effects with the perception core "
        "and writes one log row per interaction (CSV with a versioned schema).",
    )
    explore.add_argument(
        "--scenario",
        required=True,
        metavar="NAME",
        help=f"one of paper 2's experiments ({_SCENARIO_NAMES}); see affordpcl.robot.SCENARIOS",
    )
    explore.add_argument(
        "--interactions",
        type=int,
        required=True,
        metavar="N",
        help="number of interactions (log rows)",
    )
    explore.add_argument("--out", required=True, metavar="LOG", help="log file to write (CSV)")
    explore.add_argument(
        "--strategy",
        choices=_STRATEGIES,
        default="random",
        help="motivational system (default random)",
    )
    add_jobs(explore)  # parallel work cells for the random strategy
    add_common(explore)
    explore.set_defaults(run=run)


def summary(df):
    """Mean of the effects per object and action (distance and gripper_dist in cm, force in N)."""
    grouped = df.groupby(["phase", "object", "action"], sort=True)
    table = grouped[list(_SUMMARY_EFFECTS)].mean()
    table["n"] = grouped.size()
    table["moved"] = grouped["moved"].apply(lambda moved: float((moved == "moved").mean()))
    return table.reset_index()


def run(args) -> int:
    from ..robot import SCENARIOS, explore, write_log

    if args.scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario '{args.scenario}' (known: {', '.join(SCENARIOS)})")
    df = explore(
        args.scenario,
        args.interactions,
        seed=args.seed,
        strategy=args.strategy,
        progress=not args.no_progress,
        n_jobs=args.jobs,
    )
    write_log(df, args.out)
    table = summary(df)
    print(
        f"{args.scenario}: {len(df)} interactions ({args.strategy}, seed {args.seed}) "
        f"written to {args.out}"
    )
    header = [
        "phase",
        "object",
        "action",
        "n",
        "distance (cm)",
        "gripper (cm)",
        "force (N)",
        "moved",
    ]
    rows = [
        [
            r.phase,
            r.object,
            r.action,
            str(r.n),
            f"{r.distance:.1f}",
            f"{r.gripper_dist:.2f}",
            f"{r.force:.1f}",
            f"{r.moved:.0%}",
        ]
        for r in table.itertuples()
    ]
    print_table(header, rows)
    if args.json:
        write_json(
            args.json,
            {
                "scenario": args.scenario,
                "n_interactions": len(df),
                "strategy": args.strategy,
                "seed": args.seed,
                "log": args.out,
                "summary": table.to_dict(orient="records"),
            },
        )
    return 0
