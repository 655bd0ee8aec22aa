"""The main job end to end in simulation: a kitchen without its bowl, a replacement, a plan, the
robot carrying it out (what `affordpcl demo` shows).

1. A kitchen scene (`robot.kitchen`) of objects the model never saw (the built-in
   corpus drawn with another seed than the model's), the bowl left out and
   one container required, so that a right answer exists.
2. The plan "put the cube into the bowl" on that scene (`planning.plan_in_scene`):
   the bowl is missing, the replacement ranks the visible objects, the chosen
   one's accepted affordances become facts, the plan is made again.
3. The robot (`robot.tasks`) puts the cube into what was chosen, told only what
   perception saw of it (its points, in the world frame); the simulator's
   ground truth judges the result.
4. One picture: camera image | candidates ranked | affordance bars | the result.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .choices import KITCHEN_TASK

__all__ = ["KitchenJob", "execute_choice", "execute_stir", "run_kitchen_job", "world_points"]

#: The built-in corpus the scene's objects come from: the model is trained on seed 0.
SCENE_CORPUS_SEED = 1
SCENE_OBJECTS_PER_FAMILY = 2
#: The task, the kind its scene lacks, and a kind one of whose objects is always on the table.
TASK, MISSING_KIND = KITCHEN_TASK, "bowl"
CONTAINER_KINDS = ("pot", "mug", "cup", "pan", "wok", "pitcher", "glass")


@dataclass(frozen=True)
class KitchenJob:
    """What `run_kitchen_job` did.

    on_table : the objects of the scene ("id (category)").
    truth : {segment index: category of the object it covers (IoU >= 0.5)}.
    plan : the `planning.ScenePlan`.
    execution : `robot.tasks.TaskResult` of the cube task, or None (not executed, or no plan).
    seconds : wall time of the job (the model already loaded).
    """

    on_table: tuple
    truth: dict
    plan: object
    execution: object
    seconds: float

    @property
    def success(self) -> bool | None:
        return None if self.execution is None else bool(self.execution.success)

    def to_json(self) -> dict:
        execution = (
            None
            if self.execution is None
            else {
                "success": self.execution.success,
                "grasped": self.execution.grasped,
                "collided": self.execution.collided,
            }
        )
        return {
            "task": TASK,
            "missing": MISSING_KIND,
            "on_table": list(self.on_table),
            "truth": {str(k): v for k, v in self.truth.items()},
            **self.plan.to_json(),
            "execution": execution,
            "seconds": self.seconds,
        }


def _container_kind(seed: int) -> str:
    return CONTAINER_KINDS[int(np.random.default_rng(seed).integers(len(CONTAINER_KINDS)))]


def _truth(frame, kitchen, candidates) -> dict:
    """{segment: category} of the segments that are a kitchen object (IoU >= 0.5)."""
    from .evaluate.segmentation import match_objects

    labels = frame.labels()
    truth = np.where(np.isin(labels, list(kitchen)), labels, -1)
    predicted = np.full(labels.shape, -1)
    for candidate in candidates:
        predicted[candidate.indices] = candidate.object
    return {
        m.predicted_id: kitchen[m.truth_id].category
        for m in match_objects(truth, predicted)
        if m.iou >= 0.5
    }


def execute_choice(layout, points_world, *, seed: int = 0):
    """Put a cube into the object perception chose, given as its points in the world frame, in
    a work cell of `layout`; judged against the kitchen object under the target."""
    from .robot.tasks import ContainerTarget, KitchenWorkcell, place_cube, put_into

    with KitchenWorkcell(layout) as cell:
        cube = place_cube(cell, np.random.default_rng(seed))
        result = put_into(cell, cube, ContainerTarget.from_points(points_world))
        after = cell.render(np.random.default_rng(seed)).colors
    return result, after


def execute_stir(layout, tool_id: str, points_world, container_id: str, *, obstacles=None):
    """Stir in the kitchen object `container_id` with the object `tool_id` that perception
    chose, grasped where its seen points say, the hand kept clear of `obstacles` (seen points
    of everything else); world frame; judged by the simulator."""
    from .robot.tasks import KitchenWorkcell, stir_in

    with KitchenWorkcell(layout, movable=(tool_id,)) as cell:
        return stir_in(
            cell,
            cell.body_of(tool_id),
            cell.body_of(container_id),
            seen=points_world,
            obstacles=obstacles,
        )


def world_points(points, camera_pose) -> np.ndarray:
    """Points of the camera's optical frame in the world frame
    (`camera_pose`: world_from_optical)."""
    points = np.asarray(points, dtype=np.float64)
    return points @ camera_pose[:3, :3].T + camera_pose[:3, 3]


def run_kitchen_job(
    model,
    *,
    seed: int = 0,
    n_objects: int = 5,
    execute: bool = True,
    png=None,
    replace_options: dict | None = None,
) -> KitchenJob:
    """Run the job once (see the module docstring); write the picture to `png` if given."""
    from .cloud import Cloud
    from .corpus import builtin_corpus
    from .planning import plan_in_scene
    from .robot.kitchen import KitchenScene, kitchen_layout

    start = time.perf_counter()
    corpus = builtin_corpus(seed=SCENE_CORPUS_SEED, objects_per_family=SCENE_OBJECTS_PER_FAMILY)
    layout = kitchen_layout(
        corpus,
        n_objects=n_objects,
        seed=seed,
        exclude_kinds=(MISSING_KIND,),
        require=(_container_kind(seed),),
    )
    with KitchenScene(layout) as scene:
        frame = scene.render(rng=np.random.default_rng(seed))
        kitchen, pose = dict(scene.kitchen), scene.camera_pose()
    cloud = Cloud(frame.points, frame.colors)
    plan = plan_in_scene(
        TASK, cloud, model=model, known={"cube": "cube"}, replace_options=replace_options
    )
    replacement = plan.replacement
    truth = {} if replacement is None else _truth(frame, kitchen, replacement.candidates)
    execution, after = None, None
    if execute and plan.solved and replacement is not None and replacement.choice is not None:
        points = cloud.flat_points()[replacement.choice.indices]
        execution, after = execute_choice(layout, world_points(points, pose), seed=seed)
    job = KitchenJob(
        tuple(f"{p.object_id} ({p.category})" for p in kitchen.values()),
        truth,
        plan,
        execution,
        time.perf_counter() - start,
    )
    if png is not None and replacement is not None:
        from .viz import plot_replacement

        verdict = (
            "not executed"
            if execution is None
            else "the cube is in it"
            if execution.success
            else "the cube missed"
        )
        plot_replacement(
            png,
            replacement,
            shape=cloud.shape,
            rgb=cloud.colors,
            result=after,
            result_title=f"executed: {verdict}",
            missing=f"the {MISSING_KIND}",
        )
    return job
