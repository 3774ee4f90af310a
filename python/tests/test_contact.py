"""Obstacles from Python: the config's ``obstacles`` list as a keyword override or in a config dict."""

import numpy as np
import pytest
import softrod

WALL = {"kind": "plane", "origin": [0.05, 0.0, 0.0], "normal": [-1.0, 0.0, 0.0], "k": 1.0e3, "nu": 0.1}


def test_a_wall_stops_the_tip():
    free, walled = softrod.Simulation(), softrod.Simulation(obstacles=[WALL])
    for sim in (free, walled):
        for _ in range(30):
            sim.control_step([0, 0, 1, 0])
    # Without the wall F3 = 0.3 N carries the tip past x = 7 cm; the wall (rod radius 9 mm) holds it near 4.2 cm.
    assert free.tip()[0] > 0.07
    assert 0.035 < walled.tip()[0] < 0.043


def test_obstacles_in_a_config_dict():
    sim = softrod.Simulation({"obstacles": [WALL]})
    sim.run(10)
    assert np.isfinite(sim.tip()).all()


@pytest.mark.parametrize(
    "entry, named",
    [
        (dict(WALL, k=-1.0), "obstacles[0].k"),
        ({"kind": "sphere", "center": [0.0, 0.0, 0.05], "radius": 0.008, "k": 1e3, "nu": 0.1}, "overlaps"),
        ({"kind": "box"}, "box"),
    ],
)
def test_a_bad_obstacle_is_refused_by_name(entry, named):
    with pytest.raises(ValueError, match=named.replace("[", r"\[").replace("]", r"\]")):
        softrod.Simulation(obstacles=[entry])
