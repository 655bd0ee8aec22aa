"""How well the replacement job chooses: seeded kitchen scenes with known affordances.

For each need (a set of affordances a task needs of a missing object) the
evaluation builds seeded kitchen scenes from a test corpus
(`robot.kitchen.kitchen_scene`), the expected kind left out, renders them, runs
`replacement.find_replacements` and judges its answer by the simulator's
ground truth: each candidate segment is the object whose pixels it covers
(IoU >= 0.5) and is valid when that object's true labels hold every needed
affordance.

Design decisions (docs/algorithms.md, "Replacement evaluation"):

* Every `no_valid_every`-th scene has no valid object at all (every object that
  holds the needs is left out): the right answer there is no choice. The other
  scenes hold at least one valid object (one of a valid category is required,
  the category drawn from the scene's seed), so top-1 validity is measured on
  scenes where a right answer exists.
* Numbers per need: top-1 valid (scenes with a valid object whose choice is a
  valid object), accept precision and recall (over all candidates and over all
  valid objects placed), no-choice correct, and with execution the success of
  the robot's task. S as a replacement score gets a ROC over all matched
  candidates.
* Scene seeds come from one SeedSequence(seed) per need, so the numbers do not
  depend on the order or the number of jobs.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .roc import rank_auc

__all__ = ["NEEDS", "Need", "ReplacementEvaluation", "SceneOutcome", "evaluate_replacement"]

#: The IoU from which a segment is the object it overlaps.
MATCH_IOU = 0.5


@dataclass(frozen=True)
class Need:
    """What a task needs of a missing object, and the kind a task would have asked for."""

    name: str
    affordances: tuple
    expected_kind: str


NEEDS = (
    Need("container", ("pour_into", "drop_into"), "bowl"),
    Need("pourer", ("pour_from",), "pitcher"),
    Need("stirrer", ("stir_with",), "spoon"),
    Need("cutter", ("cut_with",), "knife"),
)


@dataclass(frozen=True)
class SceneOutcome:
    """One scene's answer against its truth.

    need, seed : which need, and the scene's layout seed.
    objects : corpus ids of the placed objects; valid : those valid for the need.
    chosen : corpus id of the object the chosen segment covers ("" for no object), or None
        when nothing was chosen; chosen_valid : whether that object is valid.
    candidates : [(corpus id or "", similarity S, accepted, valid)] of every segment.
    executed : None (not executed), else whether the robot's task succeeded.
    """

    need: str
    seed: int
    objects: tuple
    valid: tuple
    chosen: str | None
    chosen_valid: bool
    candidates: tuple
    executed: bool | None = None

    def to_json(self) -> dict:
        return {
            "need": self.need,
            "seed": self.seed,
            "objects": list(self.objects),
            "valid": list(self.valid),
            "chosen": self.chosen,
            "chosen_valid": self.chosen_valid,
            "executed": self.executed,
            "candidates": [
                {"object": o, "similarity": s, "accept": a, "valid": v}
                for o, s, a, v in self.candidates
            ],
        }


def _rate(hits) -> float | None:
    """The mean of a list of booleans, None for an empty one (undefined, not 0)."""
    return None if not hits else float(np.mean(hits))


@dataclass(frozen=True)
class ReplacementEvaluation:
    """Outcomes of every scene, and the numbers derived from them."""

    outcomes: tuple
    needs: tuple = NEEDS
    info: dict = field(default_factory=dict)

    def of(self, need: str) -> list:
        return [o for o in self.outcomes if o.need == need]

    def metrics(self, need: str) -> dict:
        """{top1_valid, accept_precision, accept_recall, no_choice_correct,
        execution_success, similarity_auc, n_scenes, n_no_valid_scenes} of one need."""
        scenes = self.of(need)
        with_valid = [o for o in scenes if o.valid]
        accepted = [v for o in scenes for (_, _, a, v) in o.candidates if a]
        accepted_valid = {(o.seed, c) for o in scenes for (c, _, a, v) in o.candidates if a and v}
        executed = [o.executed for o in scenes if o.executed is not None]
        return {
            "top1_valid": _rate([o.chosen_valid for o in with_valid]),
            "accept_precision": _rate(accepted),
            "accept_recall": _rate(
                [(o.seed, v) in accepted_valid for o in with_valid for v in o.valid]
            ),
            "no_choice_correct": _rate([o.chosen is None for o in scenes if not o.valid]),
            "execution_success": _rate(executed),
            "similarity_auc": self.similarity_auc(need),
            "n_scenes": len(scenes),
            "n_no_valid_scenes": len(scenes) - len(with_valid),
        }

    def similarity_scores(self, need: str | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(valid 0/1, S) of every candidate segment, of one need or of all."""
        pairs = [
            (v, s)
            for o in self.outcomes
            if need is None or o.need == need
            for (_, s, _, v) in o.candidates
        ]
        truth, scores = (
            (np.array(x, dtype=float) for x in zip(*pairs)) if pairs else (np.zeros(0), np.zeros(0))
        )
        return truth, scores

    def similarity_auc(self, need: str | None = None) -> float | None:
        """Exact ROC AUC of S ranking valid candidates above the others (None when undefined)."""
        truth, scores = self.similarity_scores(need)
        if not 0 < truth.sum() < len(truth):
            return None
        # S lies in [-1, 1]; the ranking is what the AUC measures, so map it to [0, 1].
        return rank_auc(truth, (scores + 1) / 2)

    def to_json(self) -> dict:
        per_need = {n.name: self.metrics(n.name) for n in self.needs if self.of(n.name)}

        def mean(key):
            values = [m[key] for m in per_need.values() if m[key] is not None]
            return float(np.mean(values)) if values else None

        return {
            "needs": per_need,
            **{
                key: mean(key)
                for key in (
                    "top1_valid",
                    "accept_precision",
                    "accept_recall",
                    "no_choice_correct",
                    "execution_success",
                )
            },
            "similarity_auc": self.similarity_auc(),
            "definitions": {
                n.name: {"affordances": list(n.affordances), "expected_kind": n.expected_kind}
                for n in self.needs
            },
            "info": self.info,
            "scenes": [o.to_json() for o in self.outcomes],
        }


def _valid_ids(corpus, need: Need) -> list:
    """Metric-scale objects of the corpus whose labels hold the need, not of its kind."""
    from ..corpus import AFFORDANCES

    wanted = [AFFORDANCES.index(a) for a in need.affordances]
    return sorted(
        o.id
        for o in corpus
        if o.metric_scale
        and o.category != need.expected_kind
        and all(o.affordances[k] for k in wanted)
    )


def _layout(corpus, need: Need, seed: int, index: int, n_objects: int, no_valid_every: int):
    """The kitchen layout of one scene: without any valid object, or with one required, tried
    in the seed's order among the valid objects until one fits the table."""
    from ..robot.kitchen import kitchen_layout

    valid = _valid_ids(corpus, need)
    if not valid:
        raise ValueError(
            f"the test corpus has no metric-scale object valid as a {need.name} "
            f"({', '.join(need.affordances)}) besides {need.expected_kind}s"
        )
    if no_valid_every and index % no_valid_every == no_valid_every - 1:
        return kitchen_layout(
            corpus, n_objects=n_objects, seed=seed, exclude_kinds=(need.expected_kind, *valid)
        )
    for pick in np.random.default_rng(seed).permutation(valid):
        try:
            return kitchen_layout(
                corpus,
                n_objects=n_objects,
                seed=seed,
                exclude_kinds=(need.expected_kind,),
                require=(str(pick),),
            )
        except RuntimeError:  # too long for the table region, or no stable pose
            continue
    raise ValueError(f"no valid {need.name} of the test corpus fits on the table")


def _match(frame, kitchen, candidates) -> list:
    """Corpus id ("" for none) of the object each candidate segment is."""
    labels = frame.labels()
    sizes = {body: int(np.count_nonzero(labels == body)) for body in kitchen}
    matched = []
    for candidate in candidates:
        bodies, counts = np.unique(labels[candidate.indices], return_counts=True)
        best = int(np.argmax(counts))
        body = int(bodies[best])
        if body not in kitchen:
            matched.append("")
            continue
        iou = counts[best] / (len(candidate.indices) + sizes[body] - counts[best])
        matched.append(kitchen[body].object_id if iou >= MATCH_IOU else "")
    return matched


def _one_scene(
    corpus,
    need: Need,
    model,
    seed: int,
    index: int,
    *,
    n_objects: int,
    no_valid_every: int,
    execute: bool,
    replace_options: dict,
) -> SceneOutcome:
    from ..cloud import Cloud
    from ..replacement import find_replacements
    from ..robot.kitchen import KitchenScene

    layout = _layout(corpus, need, seed, index, n_objects, no_valid_every)
    with KitchenScene(layout) as scene:
        frame = scene.render(rng=np.random.default_rng(seed))
        kitchen, camera_pose = dict(scene.kitchen), scene.camera_pose()
    result = find_replacements(
        Cloud(frame.points, frame.colors), set(need.affordances), model=model, **replace_options
    )
    names = _match(frame, kitchen, result.candidates)
    holds = {p.object_id: all(p.affords(a) for a in need.affordances) for p in kitchen.values()}
    candidates = tuple(
        (name, c.similarity, c.accept, bool(holds.get(name, False)))
        for name, c in zip(names, result.candidates)
    )
    chosen = (
        None
        if result.chosen is None
        else names[[c.object for c in result.candidates].index(result.chosen)]
    )
    executed = None
    if execute and need.name == "container" and result.choice is not None:
        from ..kitchen_job import execute_choice, world_points

        seen = world_points(frame.points.reshape(-1, 3)[result.choice.indices], camera_pose)
        executed = bool(execute_choice(layout, seen, seed=seed)[0].success)
    return SceneOutcome(
        need.name,
        seed,
        tuple(p.object_id for p in kitchen.values()),
        tuple(i for i, ok in holds.items() if ok),
        chosen,
        bool(chosen and holds.get(chosen, False)),
        candidates,
        executed,
    )


def evaluate_replacement(
    corpus,
    *,
    model="builtin",
    needs=NEEDS,
    scenes: int = 20,
    seed: int = 0,
    n_objects: int = 5,
    no_valid_every: int = 4,
    execute: bool = False,
    n_jobs: int = 1,
    progress: bool = True,
    replace_options: dict | None = None,
) -> ReplacementEvaluation:
    """Run the replacement job on `scenes` seeded kitchen scenes per need.

    Parameters
    ----------
    corpus : test corpus (metric-scale objects are used), e.g. `load_corpus(dir)`.
    model : "builtin", a model file or an `AffordanceModel`: what chooses.
    needs : sequence of Need, default NEEDS.
    scenes : int, default 20; scenes per need.
    seed : int, default 0; every scene's layout and noise derive from it.
    n_objects : int, default 5; objects per scene.
    no_valid_every : int, default 4; every such scene has no valid object (0: none).
    execute : bool, default False; run the robot's task (the container need).
    n_jobs : int, default 1; scenes in parallel (joblib processes).
    replace_options : dict of `find_replacements` options (threshold, min_similarity).
    """
    from joblib import delayed

    from ..affordance_model import AffordanceModel, load_affordance_model
    from ._jobs import run_jobs

    if isinstance(scenes, bool) or int(scenes) != scenes or scenes < 1:
        raise ValueError(f"scenes must be a positive integer, got {scenes!r}")
    if not isinstance(model, AffordanceModel):
        model = load_affordance_model(model, progress=progress)
    jobs = []
    for k, need in enumerate(needs):
        seeds = np.random.SeedSequence([seed, k]).generate_state(scenes)
        jobs += [
            delayed(_one_scene)(
                corpus,
                need,
                model,
                int(s) % 2**31,
                i,
                n_objects=n_objects,
                no_valid_every=no_valid_every,
                execute=execute,
                replace_options=dict(replace_options or {}),
            )
            for i, s in enumerate(seeds)
        ]
    outcomes = run_jobs(  # one BLAS thread per scene: the same outcomes for any n_jobs
        jobs,
        total=len(jobs),
        n_jobs=n_jobs,
        progress=progress,
        description="replacement scenes",
        unit="scene",
        leave=True,
    )
    return ReplacementEvaluation(
        tuple(outcomes),
        tuple(needs),
        {
            "seed": seed,
            "scenes": scenes,
            "n_objects": n_objects,
            "no_valid_every": no_valid_every,
            "execute": execute,
            "model": model.path,
            **dict(replace_options or {}),
        },
    )
