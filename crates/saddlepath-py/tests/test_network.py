"""saddlepath.Network: a Y learned from one demonstration per route, decided, replayed, its
ends given their own goals, and bad networks refused."""
import numpy as np
import pytest

import saddlepath
from conftest import largest_error

STEM, ARM = 5, 5
UP = list(range(STEM + ARM))
DOWN = list(range(STEM)) + list(range(STEM + ARM, STEM + 2 * ARM))


def y_edges():
    edges = [(i - 1, i) for i in range(1, STEM + ARM)]
    edges.append((STEM - 1, STEM + ARM))
    edges += [(i - 1, i) for i in range(STEM + ARM + 1, STEM + 2 * ARM)]
    return edges


def y_demos():
    """The same straight first half, then up or down: (T, Y) for each arm."""
    T = np.linspace(0.0, 1.0, 201)
    demos = []
    for side in (1.0, -1.0):
        s = T
        u = np.clip(2.0 * (s - 0.5), 0.0, None)
        x = np.where(s <= 0.5, 2.0 * s, 1.0 + u)
        y = side * u**2
        demos.append((T, np.column_stack([x, y])))
    return demos


@pytest.fixture
def y_net():
    net = saddlepath.Network(2, STEM + 2 * ARM, y_edges())
    (T1, Y1), (T2, Y2) = y_demos()
    net.imitate([UP, DOWN], [T1, T2], [Y1, Y2])
    return net


def test_both_routes_follow_their_demonstrations(y_net):
    assert y_net.ends() == [STEM + ARM - 1, STEM + 2 * ARM - 1]
    for route, (T, Y) in zip([UP, DOWN], y_demos()):
        T2, Y2 = y_net.open_loop(route=route)
        assert y_net.last_route == route
        assert largest_error(T, Y, T2, Y2) < 0.1
        np.testing.assert_allclose(Y2[-1], Y[-1], atol=0.1)


def test_dwells_are_designed_along_every_route():
    # Within a step of the request (0.01 s, then 0.005 s).
    for dwell, dt, want in [("auto", 0.01, 0.1), (0.08, 0.005, 0.08)]:
        net = saddlepath.Network(2, STEM + 2 * ARM, y_edges(), dt=dt, dwell=dwell)
        for route in (UP, DOWN):
            net.open_loop(route=route)
            assert net.last_route == route
            np.testing.assert_allclose(np.diff(net.last_entries), want, atol=dt * 1.01)
    with pytest.raises(ValueError, match="without a cycle"):
        saddlepath.Network(1, 4, [(0, 1), (0, 2), (1, 3), (2, 3), (3, 0)])
    cyclic = saddlepath.Network(1, 4, [(0, 1), (0, 2), (1, 3), (2, 3), (3, 0)], dwell="paper")
    assert cyclic.ends() == []


def test_a_decision_picks_the_arm(y_net):
    for arm, route in [(STEM, UP), (STEM + ARM, DOWN)]:
        _, Y = y_net.open_loop(decisions=[(arm, 0.5, 20, 0.5)])
        assert y_net.last_route[: STEM + 1] == route[: STEM + 1]
        assert (Y[-1, 1] > 0.5) if arm == STEM else (Y[-1, 1] < -0.5)


def test_an_end_given_its_own_goal_moves_only_its_arm(y_net):
    _, up_before = y_net.open_loop(route=UP)
    y_net.set_end_goal(DOWN[-1], [2.5, -1.5])
    _, down = y_net.open_loop(route=DOWN)
    np.testing.assert_allclose(down[-1], [2.5, -1.5], atol=1e-6)
    _, up_after = y_net.open_loop(route=UP)
    np.testing.assert_allclose(up_after[-1], up_before[-1], atol=0.01)


def test_bad_networks_and_runs_are_value_errors(y_net):
    with pytest.raises(ValueError, match="saddle 1"):
        saddlepath.Network(2, 3, [(0, 1), (1, 1)])
    with pytest.raises(ValueError, match="saddle 2"):
        saddlepath.Network(2, 3, [(0, 1)])
    with pytest.raises(ValueError, match="edges"):
        saddlepath.Network(2, 3, [(0, -1)])
    with pytest.raises(ValueError, match="dwell"):
        saddlepath.Network(2, 2, [(0, 1)], dwell=[0.5])
    with pytest.raises(ValueError, match="dwell"):
        saddlepath.Network(2, 2, [(0, 1)], dwell="soon")
    with pytest.raises(ValueError, match="dwell"):
        saddlepath.Network(2, 2, [(0, 1)], dwell=-1.0)
    with pytest.raises(ValueError, match="route"):
        y_net.open_loop(route=[0, 2, 3])
    with pytest.raises(ValueError, match="not both"):
        y_net.open_loop(route=UP, decisions=[(STEM, 0.5, None, 1.0)])
    with pytest.raises(ValueError, match="saddle 0"):
        y_net.open_loop(decisions=[(0, 0.5, None, 1.0)])
    with pytest.raises(ValueError, match="not an end"):
        y_net.set_end_goal(STEM - 1, [0.0, 0.0])
    with pytest.raises(ValueError, match="point"):
        y_net.set_end_goal(DOWN[-1], [0.0])
    (T1, Y1), _ = y_demos()
    weights = y_net.get_weights()
    with pytest.raises(ValueError, match="one demonstration per route"):
        y_net.imitate([UP, DOWN], [T1], [Y1])
    with pytest.raises(ValueError, match="route"):
        y_net.imitate([UP, UP], [T1, T1], [Y1, Y1])
    np.testing.assert_array_equal(y_net.get_weights(), weights)
    fresh = saddlepath.Network(2, STEM + 2 * ARM, y_edges())
    with pytest.raises(ValueError, match="imitate"):
        fresh.set_end_goal(DOWN[-1], [1.0, 1.0])
