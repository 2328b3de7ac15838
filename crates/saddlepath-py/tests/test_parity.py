"""saddlepath.DMP against movement_primitives' DMP, on the same weights and demonstration."""
import numpy as np
import pytest

import saddlepath
from conftest import largest_error

mp_dmp = pytest.importorskip("movement_primitives.dmp")


def mp(n_dims=2, **kw):
    return mp_dmp.DMP(n_dims=n_dims, **kw)


@pytest.mark.parametrize(
    "kw",
    [
        dict(),
        dict(execution_time=2.0, dt=0.02, n_weights_per_dim=7),
        dict(execution_time=0.5, dt=0.003, n_weights_per_dim=25),
    ],
)
def test_open_loop_matches_movement_primitives_euler_on_the_same_weights(demo, kw):
    T, Y = demo
    ref = mp(**kw)
    ref.imitate(T, Y)
    ref.configure(start_y=Y[0], goal_y=Y[-1] + np.array([0.2, -0.1]))
    T_ref, Y_ref = ref.open_loop(step_function="euler")

    ours = saddlepath.DMP(2, **kw)
    ours.set_weights(ref.get_weights())
    ours.configure(start_y=Y[0], goal_y=Y[-1] + np.array([0.2, -0.1]))
    T_ours, Y_ours = ours.open_loop()

    assert T_ours.shape == T_ref.shape
    np.testing.assert_array_equal(T_ours, T_ref)
    assert np.max(np.abs(Y_ours - Y_ref)) < 1e-8


def test_random_weights_match_too():
    rng = np.random.default_rng(7)
    w = rng.normal(0.0, 300.0, size=20)
    ref, ours = mp(), saddlepath.DMP(2)
    for m in (ref, ours):
        m.set_weights(w.copy())
        m.configure(start_y=np.array([0.1, 0.2]), goal_y=np.array([-1.0, 2.0]))
    _, Y_ref = ref.open_loop(step_function="euler")
    _, Y_ours = ours.open_loop()
    assert np.max(np.abs(Y_ours - Y_ref)) < 1e-8


def test_step_matches_movement_primitives_euler_step(demo):
    T, Y = demo
    ref, ours = mp(), saddlepath.DMP(2)
    ref.imitate(T, Y)
    ours.set_weights(ref.get_weights())
    ours.configure(start_y=Y[0], goal_y=Y[-1])
    y, yd = Y[0].copy(), np.zeros(2)
    y2, yd2 = y.copy(), yd.copy()
    for _ in range(120):
        y, yd = ref.step(y, yd, step_function="euler")
        y2, yd2 = ours.step(y2, yd2)
        assert np.max(np.abs(y - y2)) < 1e-8
        assert np.max(np.abs(yd - yd2)) < 1e-6


def test_forces_learner_is_movement_primitives_imitation(demo):
    T, Y = demo
    ref = mp()
    ref.imitate(T, Y, regularization_coefficient=1e-6)
    ours = saddlepath.DMP(2, learner="forces")
    ours.imitate(T, Y, regularization_coefficient=1e-6)
    w_ref, w_ours = ref.get_weights(), ours.get_weights()
    assert np.max(np.abs(w_ours - w_ref)) <= 1e-6 * np.max(np.abs(w_ref))


def test_default_imitation_is_at_least_as_close_as_movement_primitives(demo):
    T, Y = demo
    ref = mp()
    ref.imitate(T, Y)
    ref.configure(start_y=Y[0], goal_y=Y[-1])
    mp_error = min(
        largest_error(T, Y, *ref.open_loop()),
        largest_error(T, Y, *ref.open_loop(step_function="euler")),
    )
    ours = saddlepath.DMP(2)
    ours.imitate(T, Y)
    ours_error = largest_error(T, Y, *ours.open_loop())
    assert ours_error <= mp_error, (ours_error, mp_error)
