"""Effect detectors against the simulator's ground truth, and the actions that cause them."""

import numpy as np
import pybullet as p
import pytest

from affordpcl.robot.actions import Action
from affordpcl.robot.effects import MOVE_THRESHOLD, true_motion
from affordpcl.robot.interaction import interact
from affordpcl.robot.scenarios import SCENARIOS, Item
from affordpcl.robot.tracking import heading_change
from affordpcl.robot.workcell import Workcell


@pytest.fixture(scope="module")
def cell():
    with Workcell() as workcell:
        yield workcell


def _item(scenario, name):
    return next(item for item in SCENARIOS[scenario].items if item.name == name)


def _quaternion(axis, angle):
    return np.array(p.getQuaternionFromAxisAngle(axis, angle))


def test_true_motion_is_the_turn_about_the_vertical_folded_to_a_right_angle():
    origin = (np.zeros(3), _quaternion((0, 0, 1), 0.3))
    assert true_motion(origin, ((0.3, 0.4, 0.0), origin[1])) == pytest.approx((0.5, 0.0), abs=1e-9)
    assert true_motion(origin, (np.zeros(3), _quaternion((0, 0, 1), 0.8)))[1] == pytest.approx(0.5)
    # 120 degrees look like 60 to an axis without sign; rolling about y is no turn at all.
    assert true_motion(origin, (np.zeros(3), _quaternion((0, 0, 1), 0.3 + 2 * np.pi / 3)))[
        1
    ] == pytest.approx(np.pi / 3)
    rolled = p.multiplyTransforms((0, 0, 0), origin[1], (0, 0, 0), _quaternion((0, 1, 0), 1.0))[1]
    assert true_motion(origin, (np.zeros(3), rolled))[1] == pytest.approx(0.0, abs=1e-6)


def test_heading_change_ignores_axis_sign():
    assert heading_change(np.array([1.0, 0, 0]), np.array([-1.0, 0, 0])) == pytest.approx(0.0)
    assert heading_change(np.array([1.0, 0, 0]), np.array([0.0, 1, 0])) == pytest.approx(np.pi / 2)
    assert heading_change(np.array([1.0, 1, 0]), np.array([-1.0, 0, 0])) == pytest.approx(np.pi / 4)


def test_poke_moves_the_wheel_and_perception_agrees_with_ground_truth(cell):
    record = interact(
        cell,
        _item("acquisition", "wheel"),
        Action("poke", direction=0.0, speed=1.2),
        np.random.default_rng(0),
    )
    effects = record.effects
    assert effects.moved and effects.true_distance > 0.2
    # Measured: 3.5 mm off over 48 cm of rolling (benchmarks/README.md: a median of 1 mm,
    # at most 12 mm, over 150 pokes).
    assert effects.distance == pytest.approx(effects.true_distance, abs=0.006)
    assert effects.force > 1.0
    assert effects.gripper_dist < 0.005  # a poke strikes with closed fingers
    assert not record.outcome.motion.touched_forbidden  # the arm never touched the table


def test_no_action_moves_nothing(cell):
    record = interact(
        cell, _item("acquisition", "cart"), Action("noAction"), np.random.default_rng(1)
    )
    effects = record.effects
    assert not effects.moved and effects.true_distance < 1e-4
    assert effects.distance < MOVE_THRESHOLD / 2
    assert effects.force == 0.0


def test_push_turn_of_a_bar_is_perceived(cell):
    # An off-centre push turns the bar; its principal axis follows the truth.
    item = Item("purple_bar", ("purple_bar",), "purple_bar")
    record = interact(
        cell,
        item,
        Action("push", direction=0.5, speed=0.1, distance=0.08),
        np.random.default_rng(2),
        yaw_range=(np.pi / 2, np.pi / 2),
    )
    effects = record.effects
    assert effects.moved
    # Measured: 1.2 mm off over 6.9 cm, and 0.7 degrees off a 0.7 degree turn.
    assert effects.distance == pytest.approx(effects.true_distance, abs=0.003)
    assert effects.rotation == pytest.approx(effects.true_rotation, abs=np.radians(2))


@pytest.mark.parametrize(
    "name, pos, holds", [("bar", 0.8, True), ("bat", 0.2, True), ("bat", 0.8, False)]
)
def test_grasp_closes_on_the_bar_and_fails_beyond_the_bat_handle(cell, name, pos, holds):
    record = interact(
        cell, _item("grasp", name), Action("grasp", pos=pos), np.random.default_rng(3)
    )
    assert not record.outcome.motion.touched_forbidden
    if holds:  # the fingers stop on the object: about its 2.6-3 cm thickness apart
        assert 0.015 < record.effects.gripper_dist < 0.05
    else:  # the barrel is wider than the open gripper: the fingers close on air
        assert record.effects.gripper_dist < 0.003


def test_features_come_from_perception(cell):
    record = interact(cell, _item("grasp", "bar"), Action("noAction"), np.random.default_rng(4))
    props = record.properties
    assert props.hue == pytest.approx(232, abs=15)  # blue
    assert props.extent[0] == pytest.approx(0.40, abs=0.03)  # the bar's length
    assert props.eccentricity > 0.95
    assert props.axes[0][0] == pytest.approx(1.0, abs=0.05) or props.axes[0][0] < -0.95


def test_bad_actions_are_refused():
    with pytest.raises(ValueError, match="action must be"):
        Action("kick")
    with pytest.raises(ValueError, match="speed"):
        Action("poke", direction=0.0)
    with pytest.raises(ValueError, match="stroke"):
        Action("push", direction=0.0, speed=0.1)
    with pytest.raises(ValueError, match="pos"):
        Action("grasp", pos=1.5)
