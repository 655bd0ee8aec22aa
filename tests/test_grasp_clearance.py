"""Where a grasp from above goes when something stands beside the object: the hand is kept
clear of what is seen around it (robot.actions.clear_grasp_position)."""

from __future__ import annotations

import numpy as np
import pytest

from affordpcl.robot.actions import Target, clear_grasp_position, grasp_point
from affordpcl.sim.layout import TABLE_TOP_Z

# A 20 cm stick lying along x on the table, 1 cm thick, 2 cm high.
_STICK = np.array(
    [
        [x, y, TABLE_TOP_Z + z]
        for x in np.linspace(0, 0.2, 41)
        for y in (-0.005, 0.005)
        for z in (0.0, 0.02)
    ]
)
STICK = Target(_STICK, np.array([1.0, 0.0, 0.0]), TABLE_TOP_Z)


def _box(x, y, height):
    """Points of a box's top and sides: x and y ranges, metres above the table."""
    xs, ys = np.linspace(*x, 9), np.linspace(*y, 9)
    zs = TABLE_TOP_Z + np.linspace(0.0, height, 9)
    return np.array([[a, b, c] for a in xs for b in ys for c in zs])


def test_with_nothing_around_the_preferred_position_is_kept():
    assert clear_grasp_position(STICK, 0.12, np.zeros((0, 3))) == 0.12


def test_the_table_itself_is_no_obstacle():
    table = np.array(
        [
            [x, y, TABLE_TOP_Z + 0.002]
            for x in np.linspace(-0.2, 0.4, 30)
            for y in np.linspace(-0.2, 0.2, 30)
        ]
    )
    assert clear_grasp_position(STICK, 0.12, table) == 0.12


def test_a_tall_box_beside_one_end_moves_the_grasp_past_the_palm():
    # The palm spans 10.8 cm across the stick: a box 6-10 cm to its side, 15 cm tall, over the
    # stick's first 6 cm is in the way of a grasp at 12 % (2.4 cm along) but not at its far end.
    box = _box((0.0, 0.06), (0.06, 0.10), 0.15)
    pos = clear_grasp_position(STICK, 0.12, box)
    assert pos != 0.12
    x = grasp_point(STICK, pos)[0][0]
    assert x > 0.06 + 0.036  # the box's edge and the palm's half-width along the stick
    # and it is the nearest clear one: the position before it is blocked.
    assert clear_grasp_position(STICK, pos - 0.05, box) >= pos - 1e-9


def test_a_low_neighbour_under_the_palm_does_not_move_it():
    # 1.5 cm high at 8 cm to the side: under the palm, which stays 3.5 cm above the fingertips.
    low = _box((0.0, 0.06), (0.07, 0.10), 0.015)
    assert clear_grasp_position(STICK, 0.12, low) == 0.12


def test_when_nothing_is_clear_the_preferred_position_stands():
    wall = _box((-0.1, 0.3), (0.06, 0.10), 0.15)
    assert clear_grasp_position(STICK, 0.12, wall) == 0.12


@pytest.mark.parametrize("bad", [np.zeros((4, 2)), np.zeros(6)])
def test_obstacles_must_be_points(bad):
    with pytest.raises(ValueError, match=r"obstacles must be an \(n, 3\) array"):
        clear_grasp_position(STICK, 0.12, bad)
