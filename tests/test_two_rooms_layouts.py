"""Layouts of the two rooms drawn by rule from a seed (issue 22: R11 beside the built-in rooms;
nothing was chosen on them)."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from snakelab.tasks.avoidance import TrackingWithAvoidance
from snakelab.tasks.scenes import (LAYOUT_CLEARANCE, LAYOUT_RANGES, TWO_ROOMS_OBSTACLES,
                                   two_rooms, two_rooms_layouts)


def test_layouts_are_drawn_by_rule_from_a_seed():
    layouts = two_rooms_layouts(8, seed=0)
    assert len(layouts) == 8 and layouts == two_rooms_layouts(8, seed=0)
    assert layouts != two_rooms_layouts(8, seed=1)
    for lay in layouts:
        for name, (lo, hi) in LAYOUT_RANGES.items():
            value = lay[name] / (lay["corridor_width"] / 2 - 0.4) if name == "lane" else lay[name]
            assert lo - 1e-2 <= value <= hi + 1e-2, (name, lay)
        assert [o[:2] for o in lay["obstacles"]] == [o[:2] for o in TWO_ROOMS_OBSTACLES]
        w = two_rooms(**lay)
        pts = np.asarray(w.extras["path_points"])
        for obj in w.objects[-4:]:                        # the four obstacles, added last
            assert np.min(np.hypot(*(pts - np.asarray(obj.center)).T)) > LAYOUT_CLEARANCE
    # every layout can be run: the snake's start and the target's path are clear
    TrackingWithAvoidance([functools.partial(two_rooms, **lay) for lay in layouts])
    with pytest.raises(ValueError, match="n"):
        two_rooms_layouts(0)


@pytest.mark.parametrize("seed", [126, 871, 2386])
def test_layouts_of_any_seed_are_scenes_two_rooms_accepts(seed):
    # these seeds drew a lane that rounded up past its limit (871, 2386) and a small room with a
    # narrow corridor whose loop begins in the corridor (126): two_rooms refused them
    for lay in two_rooms_layouts(8, seed=seed):
        assert lay["lane"] <= lay["corridor_width"] / 2 - 0.4
        two_rooms(**lay)
