"""Kitchen scenes from corpus meshes, and the container task on the Panda harness."""

import os

import numpy as np
import pybullet as p
import pytest

from affordpcl.corpus import builtin_corpus, load_corpus
from affordpcl.robot.footprints import clip_polygon, polygon_area, polygon_distance, polygons_apart
from affordpcl.robot.kitchen import (
    KITCHEN_REGION,
    KitchenScene,
    hull_mesh,
    kitchen_layout,
    resting_orientation,
)
from affordpcl.robot.objects import mesh_object
from affordpcl.robot.tasks import (
    CUBE_REGION,
    CUBE_ROOM,
    ContainerTarget,
    KitchenWorkcell,
    container_episode,
    container_target,
    containment,
    place_cube,
    put_into,
    stir_in,
)
from affordpcl.sim.layout import TABLE_TOP_Z

SHARED_CORPUS = "/work/shared/data/objects"


@pytest.fixture(scope="module")
def corpus():
    return builtin_corpus(seed=0)


@pytest.fixture(scope="module")
def layout(corpus):
    """A kitchen without a bowl, with a pot to put things into."""
    return kitchen_layout(corpus, n_objects=5, seed=1, exclude_kinds=("bowl",), require=("pot",))


@pytest.fixture(scope="module")
def scene(layout):
    with KitchenScene(layout) as kitchen:
        yield kitchen


def _poses(layout):
    return [
        (pl.object_id, pl.position.round(9).tolist(), pl.orientation.round(9).tolist())
        for pl in layout
    ]


# ------------------------------------------------------------------ layouts


def test_the_same_seed_gives_the_same_layout_and_another_seed_another(corpus, layout):
    again = kitchen_layout(corpus, n_objects=5, seed=1, exclude_kinds=("bowl",), require=("pot",))
    other = kitchen_layout(corpus, n_objects=5, seed=2, exclude_kinds=("bowl",), require=("pot",))
    assert _poses(again) == _poses(layout)
    assert _poses(other) != _poses(layout)


def test_the_expected_kind_is_left_out_and_the_required_one_is_there(layout):
    categories = layout.categories()
    assert len(categories) == 5
    assert "bowl" not in categories and "pot" in categories
    assert layout.placements[0].category == "pot"  # required kinds are placed first
    assert layout.with_affordance("drop_into")


def test_footprints_do_not_overlap_and_lie_in_the_region(layout):
    (x0, x1), (y0, y1) = KITCHEN_REGION
    for k, a in enumerate(layout.placements):
        assert np.all(a.footprint >= (x0, y0)) and np.all(a.footprint <= (x1, y1))
        for b in layout.placements[k + 1 :]:
            assert polygon_area(clip_polygon(a.footprint, b.footprint)) == 0.0
            assert polygons_apart(a.footprint, b.footprint, 0.03)


def test_unknown_or_contradictory_kinds_are_refused(corpus):
    with pytest.raises(ValueError, match="both required and excluded"):
        kitchen_layout(corpus, exclude_kinds=("pot",), require=("pot",))
    with pytest.raises(ValueError, match="no usable object"):
        kitchen_layout(corpus, require=("spaceship",))
    pots = builtin_corpus(seed=0, objects_per_family=4, families=("pot",), include_pybullet=False)
    with pytest.raises(RuntimeError, match="fit"):
        kitchen_layout(pots, n_objects=3, seed=0, region=((-0.3, 0.0), (-0.15, 0.15)))


def test_a_spot_kept_free_stays_clear_and_the_cube_is_put_there(corpus):
    layout = kitchen_layout(
        corpus, n_objects=6, seed=4, exclude_kinds=("bowl",), keep_free=CUBE_ROOM
    )
    (x0, x1), (y0, y1) = CUBE_REGION
    assert x0 <= layout.free_xy[0] <= x1 and y0 <= layout.free_xy[1] <= y1
    for pl in layout:
        clearance = CUBE_ROOM[1](pl.top_z - TABLE_TOP_Z)
        assert polygon_distance(layout.free_xy, pl.footprint) >= clearance >= 0.07
    with KitchenWorkcell(layout) as cell:
        cube = place_cube(cell, 0)
        np.testing.assert_allclose(cell.pose(cube.body)[0][:2], layout.free_xy, atol=0.002)
        assert cell.objects[cube.body] == "cube"


# -------------------------------------------------------------- geometry helpers


def test_polygon_helpers():
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
    assert polygon_area(square) == pytest.approx(1.0)
    assert polygon_area(clip_polygon(square, square + 0.5)) == pytest.approx(0.25)
    assert polygon_area(clip_polygon(square, square + 2)) == 0.0
    assert polygons_apart(square, square + (1.5, 0), 0.4)
    assert not polygons_apart(square, square + (1.5, 0), 0.6)
    assert polygon_distance((0.5, 0.5), square) == 0.0
    assert polygon_distance((2.0, 0.5), square) == pytest.approx(1.0)


def test_an_upright_mug_stays_up_and_a_standing_plate_falls_over(corpus):
    mug = hull_mesh(corpus.objects["mug_000"].load_mesh())
    assert resting_orientation(mug) is not None
    plate = corpus.objects["plate_000"].load_mesh()
    on_edge = type(plate)(plate.vertices[:, [0, 2, 1]], plate.faces[:, ::-1])  # stood on its rim
    assert resting_orientation(hull_mesh(on_edge)) is None


# ------------------------------------------------------------------ scenes


def test_objects_stand_on_the_table_where_placed(scene):
    for body, placement in scene.kitchen.items():
        footprint, low, high = scene.bounds(body)
        assert low[2] == pytest.approx(TABLE_TOP_Z, abs=1e-6)
        np.testing.assert_allclose(high, placement.high, atol=1e-6)
        # The same polygon (from all vertices, not the hull's: vertex lists may differ).
        area = polygon_area(placement.footprint)
        assert polygon_area(footprint) == pytest.approx(area, rel=1e-6)
        assert polygon_area(clip_polygon(footprint, placement.footprint)) == pytest.approx(area)
        np.testing.assert_allclose(scene.pose(body)[0], placement.position, atol=1e-6)
        # (pybullet's closest points and AABBs of concave meshes are too loose to check
        # against: the dynamic test below shows the poses are physical resting poses.)


def test_dynamic_objects_stay_put_once_settled(layout):
    """The resting poses are stable: as free bodies the objects neither slide nor tip."""
    with KitchenScene(layout, fixed=False, settle_steps=240) as dynamic:
        for body, placement in dynamic.kitchen.items():
            position, orientation = dynamic.pose(body)
            assert np.linalg.norm(position - placement.position) < 0.005, placement.object_id
            turn = 2 * np.arccos(min(1.0, abs(float(np.dot(orientation, placement.orientation)))))
            assert np.degrees(turn) < 5, placement.object_id
            speed = np.linalg.norm(p.getBaseVelocity(body, physicsClientId=dynamic.client_id)[0])
            assert speed < 0.01, placement.object_id


def test_the_frame_labels_every_object_and_the_scene_knows_its_truth(scene):
    frame = scene.render()
    assert frame.points.shape == (480, 640, 3) and frame.object_ids.shape == (480, 640)
    visible = scene.visible_pixels(frame)
    assert set(visible) == set(scene.kitchen) and min(visible.values()) > 100
    for body, placement in scene.kitchen.items():
        assert scene.objects[body] == placement.object_id
        assert placement.affordances.shape == (11,) and placement.category
        # The labelled points lie inside the object's bounds.
        points = frame.world_points()[(frame.object_ids == body) & np.isfinite(frame.depth)]
        inside = np.all((points > placement.low - 0.02) & (points < placement.high + 0.02), axis=1)
        assert inside.mean() > 0.95


@pytest.mark.skipif(not os.path.isdir(SHARED_CORPUS), reason="shared corpus not available")
def test_a_kitchen_of_real_meshes_uses_only_metric_ones():
    real = load_corpus(SHARED_CORPUS, check_meshes=False)
    layout = kitchen_layout(real, n_objects=5, seed=0, exclude_kinds=("bowl",), require=("plate",))
    assert all(real.objects[pl.object_id].metric_scale for pl in layout)
    assert "bowl" not in layout.categories() and "plate" in layout.categories()
    with KitchenScene(layout, noise_free=True) as kitchen:
        visible = kitchen.visible_pixels(kitchen.render())
        assert min(visible.values()) > 50


def test_the_mesh_helpers_make_static_concave_bodies(corpus, scene):
    body = next(iter(scene.kitchen))
    assert p.getDynamicsInfo(body, -1, physicsClientId=scene.client_id)[0] == 0.0  # static
    model = mesh_object("bowl", corpus.objects["bowl_000"].load_mesh(), concave=True)
    assert model.parts[0].concave
    with pytest.raises(ValueError, match="concave"):
        type(model.parts[0])("box", (0.1, 0.1, 0.1), 0.1, (1, 0, 0, 1), concave=True)


# --------------------------------------------------------------- the task


@pytest.mark.parametrize("seed", [1, 3])
def test_the_cube_goes_into_the_true_container(corpus, seed):
    layout = kitchen_layout(
        corpus, n_objects=5, seed=seed, exclude_kinds=("bowl",), require=("pot",)
    )
    pot = layout.placements[0].object_id
    result = container_episode(layout, pot, seed=seed)
    assert result.grasped and not result.collided
    assert result.success, result.containment


def test_a_knife_is_no_container(corpus):
    layout = kitchen_layout(
        corpus, n_objects=5, seed=0, exclude_kinds=("bowl",), require=("knife",)
    )
    knife = next(pl.object_id for pl in layout if pl.category == "knife")
    result = container_episode(layout, knife, seed=0)
    assert result.grasped
    assert result.success is False
    assert not (result.containment.in_footprint and result.containment.above_table)


def test_what_perception_sees_of_the_container_is_enough(layout, scene):
    """A target made from the rendered points of the pot, as perception would give it."""
    pot = next(body for body, pl in scene.kitchen.items() if pl.category == "pot")
    frame = scene.render()
    points = frame.world_points()[(frame.object_ids == pot) & np.isfinite(frame.depth)]
    target = ContainerTarget.from_points(points)
    with KitchenWorkcell(layout) as cell:
        cube = place_cube(cell, np.random.default_rng(5))
        truth = cell.body_of(scene.objects[pot])
        np.testing.assert_allclose(cell.pose(truth)[0], scene.pose(pot)[0], atol=1e-9)
        result = put_into(cell, cube, target)
        assert result.container == truth  # found under the target's centroid
        assert result.success, result.containment
        # Judging again, and against another object, from the same ground truth.
        assert containment(cell, cube, truth).success
        other = next(body for body in cell.kitchen if body != truth)
        assert not containment(cell, cube, other).success


def test_container_targets_from_the_truth(layout):
    with KitchenWorkcell(layout) as cell:
        pot = cell.body_of(layout.placements[0].object_id)
        target = container_target(cell, pot)
        placement = cell.kitchen[pot]
        assert target.top_z == pytest.approx(placement.top_z)
        np.testing.assert_allclose(target.extent, placement.extent, atol=1e-9)
        assert polygon_distance(target.centroid[:2], placement.footprint) == 0.0
        assert set(cell.robot.forbidden) == {cell.table, *cell.kitchen}
    with pytest.raises(ValueError, match="finite"):
        ContainerTarget((0, 0, np.nan), (0.1, 0.1, 0.1))


# ------------------------------------------------------------- stirring


def _stir(corpus, seed, container_kind):
    layout = kitchen_layout(
        corpus, n_objects=4, seed=seed, exclude_kinds=("bowl",), require=(container_kind, "spoon")
    )
    spoon = next(pl.object_id for pl in layout if pl.category == "spoon")
    container = next(pl.object_id for pl in layout if pl.category == container_kind)
    with KitchenWorkcell(layout, movable=(spoon,)) as cell:
        assert cell.body_of(spoon) not in cell.robot.forbidden
        return stir_in(cell, cell.body_of(spoon), cell.body_of(container))


def test_a_spoon_stirs_in_the_pot(corpus):
    result = _stir(corpus, 1, "pot")
    assert result.grasped and not result.collided
    assert result.success and result.reach == 1.0 and result.depth > 0.03


def test_a_spoon_grasped_where_the_camera_saw_it_stirs_in_the_pot(corpus):
    """The grasp planned from the spoon's seen points, the hand kept off everything else seen."""
    from affordpcl.kitchen_job import execute_stir, world_points

    layout = kitchen_layout(
        corpus, n_objects=4, seed=1, exclude_kinds=("bowl",), require=("pot", "spoon")
    )
    spoon = next(pl for pl in layout if pl.category == "spoon").object_id
    pot = next(pl for pl in layout if pl.category == "pot").object_id
    with KitchenScene(layout) as scene:
        frame = scene.render(rng=np.random.default_rng(1))
        body = next(b for b, pl in scene.kitchen.items() if pl.object_id == spoon)
        pose = scene.camera_pose()
    points, labels = frame.points.reshape(-1, 3), frame.labels().reshape(-1)
    seen = np.isfinite(points).all(axis=1)
    spoon_points = world_points(points[seen & (labels == body)], pose)
    others = world_points(points[seen & (labels != body)], pose)
    assert len(spoon_points) > 100
    result = execute_stir(layout, spoon, spoon_points, pot, obstacles=others)
    assert result.grasped and not result.collided
    assert result.success and result.reach == 1.0 and result.depth > 0.03


def test_a_knife_is_nothing_to_stir_in(corpus):
    result = _stir(corpus, 0, "knife")
    assert result.grasped and not result.success and result.reach == 0.0


@pytest.mark.xfail(
    strict=True,
    reason="the demo kitchen's fork (805 pixels, lying flat) gets no segment at all: not "
    "rejected, its points go with the table plane",
)
def test_every_object_of_the_demo_kitchen_is_segmented():
    """The demo's scene (kitchen_job at seed 0): each of the five objects is one segment
    with IoU >= 0.9. Measured: pitcher 0.985, toy 0.923, cans 0.971 and 0.973, fork none."""
    from affordpcl.evaluate import match_objects
    from affordpcl.kitchen_job import (
        MISSING_KIND,
        SCENE_CORPUS_SEED,
        SCENE_OBJECTS_PER_FAMILY,
        _container_kind,
    )
    from affordpcl.perception import segment_objects

    corpus = builtin_corpus(seed=SCENE_CORPUS_SEED, objects_per_family=SCENE_OBJECTS_PER_FAMILY)
    layout = kitchen_layout(
        corpus, n_objects=5, seed=0, exclude_kinds=(MISSING_KIND,), require=(_container_kind(0),)
    )
    with KitchenScene(layout) as kitchen:
        frame = kitchen.render(rng=np.random.default_rng(0))
        objects = dict(kitchen.kitchen)
    labels = frame.labels().reshape(-1)
    truth = np.where(np.isin(labels, list(objects)), labels, -1)
    segmentation = segment_objects(frame.points, frame.colors, describe=False)
    matches = match_objects(truth, segmentation.labels(truth.size))
    ious = {objects[m.truth_id].category: round(m.iou, 3) for m in matches}
    assert len({m.predicted_id for m in matches} - {-1}) == len(matches) == 5, ious
    assert min(m.iou for m in matches) >= 0.9, ious
    assert len(segmentation.objects) == 5
