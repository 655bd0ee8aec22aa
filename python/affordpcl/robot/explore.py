"""Exploration runs: the motivational system drives interactions, each becomes a log row.

:func:`explore` builds one :class:`~affordpcl.robot.workcell.Workcell` and runs
``n_interactions`` interactions of a scenario in it. Seeding: one generator,
``numpy.random.default_rng(seed)``, makes every choice of the strategy and
every action parameter; each interaction gets its own child generator
(``SeedSequence(seed).spawn``) for the drop point and the sensor noise, and
pybullet is deterministic given the same calls, so the same seed gives the
same log.

With the random strategy no choice depends on an outcome: the whole plan
(object, action and parameters of every interaction) is drawn first, in the
order the sequential loop draws it, and the interactions then run in chunks,
each chunk in a work cell of its own, in parallel (``n_jobs``, or on a Dask
cluster: `affordpcl.parallel`). An interaction gives the same row in a fresh
work cell as in a used one (it clears the cell first), so the log is the same
however it was split. The informed strategy chooses from the outcomes so far
and runs one interaction after the other.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

from ..parallel import iter_tasks, scheduler_address
from .interaction import interact
from .log import SCHEMA, validate
from .motivation import PRIMARY_EFFECT, Strategy
from .scenarios import SCENARIOS

_SMALL_AREA, _LARGE_AREA = 40.0, 120.0  # cm^2 of visible area between the size classes
_ELONGATED = 0.85  # eccentricity from which an object counts as elongated
_CM, _CM2 = 100.0, 1e4
#: Interactions per parallel task of a random exploration (each task builds a work cell).
CHUNK = 8


def _size_class(area_cm2: float) -> str:
    return "small" if area_cm2 < _SMALL_AREA else "medium" if area_cm2 < _LARGE_AREA else "large"


def _row(index, seed, scenario, phase, item, action, record) -> dict:
    props, effects = record.properties, record.effects
    area = props.area * _CM2
    return {
        "interaction": index,
        "seed": seed,
        "scenario": scenario.name,
        "phase": phase,
        "object": item.name,
        "objectBottom": item.bottom,
        "objectTop": item.top,
        "colour": props.colour_name,
        "size": _size_class(area),
        "shape": "elongated" if props.eccentricity >= _ELONGATED else "compact",
        "hue": props.hue,
        "area": area,
        "extent": props.extent[0] * _CM,
        "eccentricity": props.eccentricity,
        "action": action.name,
        "direction": np.degrees(action.direction),
        "speed": action.speed,
        "push_distance": action.distance * _CM,
        "pos": action.pos,
        "distance": effects.distance * _CM,
        "rotation": np.degrees(effects.rotation),
        "moved": "moved" if effects.moved else "still",
        "gripper_dist": effects.gripper_dist * _CM,
        "force": effects.force,
        "true_distance": effects.true_distance * _CM,
        "true_rotation": np.degrees(effects.true_rotation),
    }


def explore(
    scenario: str,
    n_interactions: int,
    *,
    seed: int = 0,
    strategy: str = "random",
    progress: bool = True,
    workcell=None,
    n_jobs: int = 1,
) -> pd.DataFrame:
    """Run an exploration and return its log.

    Parameters
    ----------
    scenario : str
        A key of :data:`~affordpcl.robot.SCENARIOS`.
    n_interactions : int
        Rows of the log, >= 1 (validation rows included, for the scenarios that have them).
    seed : int, default 0
    strategy : {"random", "informed"}, default "random"
        See :mod:`affordpcl.robot.motivation`.
    progress : bool, default True
        Show a tqdm progress bar.
    workcell : Workcell, optional
        Reuse one (it is cleared before each interaction); default a new one,
        closed at the end.
    n_jobs : int, default 1
        Parallel work cells for the random strategy (joblib processes; -1: all
        cores); on a Dask cluster inside `affordpcl.parallel.on_cluster`. The
        log does not depend on it. Not with a given `workcell`.

    Returns
    -------
    pandas.DataFrame
        One row per interaction, columns as :data:`affordpcl.robot.log.SCHEMA`.
    """
    if scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r}; choose from {sorted(SCENARIOS)}")
    if (
        isinstance(n_interactions, bool)
        or not isinstance(n_interactions, (int, np.integer))
        or n_interactions < 1
    ):
        raise ValueError(f"n_interactions must be an integer >= 1, got {n_interactions!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    if isinstance(n_jobs, bool) or not isinstance(n_jobs, (int, np.integer)) or n_jobs == 0:
        raise ValueError(f"n_jobs must be a non-zero integer, got {n_jobs!r}")
    spec = SCENARIOS[scenario]
    rng = np.random.default_rng(seed)
    n_validation = spec.n_validation(n_interactions)
    phases = [
        ("train", spec.items, n_interactions - n_validation),
        ("validation", spec.validation, n_validation),
    ]
    if strategy == "random" and workcell is None and (n_jobs != 1 or scheduler_address()):
        rows = _explore_planned(scenario, seed, phases, rng, n_jobs, progress)
    else:
        rows = _explore_in(workcell, scenario, seed, strategy, phases, rng, progress)
    return validate(pd.DataFrame(rows, columns=list(SCHEMA)))


def _explore_in(workcell, scenario, seed, strategy, phases, rng, progress) -> list:
    """Rows of the interactions run one after the other in `workcell` (None: a new one)."""
    from .workcell import Workcell

    spec = SCENARIOS[scenario]
    n_interactions = sum(count for _, _, count in phases)
    children = np.random.SeedSequence(seed).spawn(n_interactions)
    own = workcell is None
    workcell = Workcell() if own else workcell
    rows = []
    try:
        with tqdm(
            total=n_interactions,
            desc=f"explore {scenario}",
            disable=not progress,
            unit="interaction",
        ) as bar:
            for phase, items, count in phases:
                if count == 0:
                    continue
                arms = [(item, action) for item in items for action in spec.actions]
                chooser = Strategy(strategy, len(arms), rng)
                for _ in range(count):
                    arm = chooser.choose()
                    item, name = arms[arm]
                    action = spec.sample_action(name, rng)
                    index = len(rows)
                    record = interact(
                        workcell,
                        item,
                        action,
                        np.random.default_rng(children[index]),
                        xy_jitter=spec.xy_jitter,
                        yaw_range=spec.yaw_range,
                    )
                    row = _row(index, seed, spec, phase, item, action, record)
                    chooser.update(arm, row[PRIMARY_EFFECT[name]])
                    rows.append(row)
                    bar.update()
    finally:
        if own:
            workcell.close()
    return rows


def _planned(spec, phases, rng) -> list:
    """[(phase, item index, action)] of a random exploration, drawn as `_explore_in` draws
    them (the random strategy's update changes no choice)."""
    plan = []
    for phase, items, count in phases:
        if count == 0:
            continue
        arms = [(k, action) for k in range(len(items)) for action in spec.actions]
        chooser = Strategy("random", len(arms), rng)
        for _ in range(count):
            k, name = arms[chooser.choose()]
            plan.append((phase, k, spec.sample_action(name, rng)))
    return plan


def _explore_planned(scenario, seed, phases, rng, n_jobs, progress) -> list:
    """Rows of a random exploration, its plan drawn first and run in parallel chunks."""
    from joblib import delayed

    plan = _planned(SCENARIOS[scenario], phases, rng)
    starts = range(0, len(plan), CHUNK)
    chunks = iter_tasks(
        (
            delayed(_run_chunk)(scenario, seed, start, plan[start : start + CHUNK])
            for start in starts
        ),
        total=len(starts),
        n_jobs=n_jobs,
        description=f"explore {scenario} ({CHUNK} per task)",
        unit="task",
        progress=progress,
    )
    return [row for chunk in chunks for row in chunk]


def _run_chunk(scenario, seed, start, plan) -> list:
    """Rows of interactions `start`, `start` + 1, ... of the plan, in a work cell of their own."""
    from .workcell import Workcell

    spec = SCENARIOS[scenario]
    children = np.random.SeedSequence(seed).spawn(start + len(plan))[start:]
    items = {"train": spec.items, "validation": spec.validation}
    rows = []
    with Workcell() as workcell:
        for index, ((phase, k, action), child) in enumerate(zip(plan, children), start):
            item = items[phase][k]
            record = interact(
                workcell,
                item,
                action,
                np.random.default_rng(child),
                xy_jitter=spec.xy_jitter,
                yaw_range=spec.yaw_range,
            )
            rows.append(_row(index, seed, spec, phase, item, action, record))
    return rows
