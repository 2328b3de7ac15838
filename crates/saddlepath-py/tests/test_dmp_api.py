"""The public-API checks of movement_primitives' DMP tests, run against saddlepath.DMP."""
import numpy as np
import pytest

from saddlepath import DMP


def test_dmp_step_function_unknown():
    dmp = DMP(n_dims=1)
    with pytest.raises(ValueError, match="Step function"):
        dmp.open_loop(step_function="unknown")


def test_dmp1d_imitation_and_open_loop():
    T = np.linspace(0.0, 1.0, 101)
    Y = np.cos(2.0 * np.pi * T)[:, np.newaxis]
    dmp = DMP(n_dims=1, execution_time=1.0, dt=0.01, n_weights_per_dim=6)
    dmp.imitate(T, Y)
    dmp.configure(start_y=Y[0], goal_y=Y[-1])
    T2, Y2 = dmp.open_loop()
    assert T2.shape == (101,)
    assert Y2.shape == (101, 1)
    np.testing.assert_array_almost_equal(Y, Y2, decimal=1)


def test_dmp_zero_weights_go_straight_to_the_goal():
    dmp = DMP(n_dims=2)
    dmp.configure(start_y=np.zeros(2), goal_y=np.ones(2))
    T, Y = dmp.open_loop()
    np.testing.assert_array_almost_equal(Y[-1], np.ones(2), decimal=2)
    # Critically damped: no overshoot.
    assert np.all(Y <= 1.0 + 1e-9)
    assert np.all(np.diff(Y[:, 0]) >= -1e-12)


def test_dmp_change_goal():
    T = np.linspace(0.0, 1.0, 101)
    Y = np.column_stack([np.cos(np.pi * T), np.sin(np.pi * T)])
    dmp = DMP(n_dims=2, n_weights_per_dim=10)
    dmp.imitate(T, Y)
    new_goal = np.array([0.5, 0.5])
    dmp.configure(start_y=Y[0], goal_y=new_goal)
    _, Y2 = dmp.open_loop()
    np.testing.assert_array_almost_equal(Y2[0], Y[0])
    np.testing.assert_array_almost_equal(Y2[-1], new_goal, decimal=2)


def test_dmp_run_t_longer_than_execution_time():
    dmp = DMP(n_dims=1, execution_time=1.0, dt=0.01)
    dmp.configure(start_y=np.zeros(1), goal_y=np.ones(1))
    T, Y = dmp.open_loop(run_t=2.0)
    assert len(T) == 201
    np.testing.assert_array_almost_equal(Y[-1], np.ones(1), decimal=4)


def test_dmp_execution_time_and_dt():
    dmp = DMP(n_dims=1, execution_time=2.0, dt=0.1)
    assert dmp.execution_time_ == 2.0
    assert dmp.dt_ == 0.1
    T, _ = dmp.open_loop()
    assert len(T) == 21


def test_n_weights():
    dmp = DMP(n_dims=3, n_weights_per_dim=7)
    assert dmp.n_weights == 21
    assert dmp.get_weights().shape == (21,)


def test_get_set_weights():
    dmp = DMP(n_dims=2, n_weights_per_dim=5)
    w = np.arange(10, dtype=float)
    dmp.set_weights(w)
    np.testing.assert_array_equal(dmp.get_weights(), w)
    dmp.set_weights(w.reshape(2, 5))
    np.testing.assert_array_equal(dmp.get_weights(), w)


def test_invalid_regularization():
    T = np.linspace(0.0, 1.0, 11)
    Y = T[:, np.newaxis]
    dmp = DMP(n_dims=1)
    with pytest.raises(ValueError, match="Regularization coefficient must be >= 0"):
        dmp.imitate(T, Y, regularization_coefficient=-1.0)


def test_step_through_and_reset():
    T = np.linspace(0.0, 1.0, 101)
    Y = np.column_stack([np.cos(np.pi * T), np.sin(np.pi * T)])
    dmp = DMP(n_dims=2)
    dmp.imitate(T, Y)
    _, Y_open = dmp.open_loop()
    y, yd = dmp.start_y, np.zeros(2)
    stepped = [y]
    for _ in range(100):
        y, yd = dmp.step(y, yd)
        stepped.append(y)
    np.testing.assert_allclose(np.array(stepped), Y_open, rtol=0, atol=1e-12)
    assert dmp.t == pytest.approx(1.0)
    dmp.reset()
    assert dmp.t == 0.0
    y2, _ = dmp.step(dmp.start_y, np.zeros(2))
    np.testing.assert_array_equal(y2, stepped[1])


def test_configure_checks_lengths():
    dmp = DMP(n_dims=2)
    with pytest.raises(ValueError, match="start_y"):
        dmp.configure(start_y=np.zeros(3))
    with pytest.raises(ValueError, match="goal_y"):
        dmp.configure(goal_y=np.zeros(1))


def test_paper_variant_is_one_parameter_away():
    T = np.linspace(0.0, 10.0, 77)
    Y = np.column_stack([np.cos(0.3 * T), np.sin(0.3 * T)])
    dmp = DMP(n_dims=2, execution_time=10.0, n_weights_per_dim=10, variant="paper")
    assert dmp.variant == "paper"
    assert dmp.gains == (4.0, 1.0)
    dmp.imitate(T, Y)
    T2, Y2 = dmp.open_loop()
    assert len(T2) == 1001
    assert np.max(np.abs(Y2[-1] - Y[-1])) < 0.05
    y, yd = dmp.start_y, np.zeros(2)
    for k in range(1, 1001):
        y, yd = dmp.step(y, yd)
    np.testing.assert_array_equal(y, Y2[-1])


def test_dmps_with_other_constants_in_between_give_the_same_run():
    w = np.linspace(-50.0, 50.0, 20)
    runs = []
    for kw in (dict(), dict(execution_time=2.0), dict(n_weights_per_dim=10)):
        dmp = DMP(n_dims=2, **kw)
        dmp.set_weights(w)
        dmp.configure(start_y=np.zeros(2), goal_y=np.ones(2))
        runs.append(dmp.open_loop()[1])
    np.testing.assert_array_equal(runs[0], runs[2])
    assert runs[1].shape == (201, 2)
