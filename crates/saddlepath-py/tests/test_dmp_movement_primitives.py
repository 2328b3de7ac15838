"""movement_primitives' own DMP tests (its `test/test_dmp.py`), with the same inputs and the same
tolerances, run against `saddlepath.DMP`. The changes: `set_weights` instead of assigning
`forcing_term.weights`; pytest instead of nose; `test_compare_integrators` left out
(`saddlepath.DMP` integrates by Euler only and refuses `step_function="rk4"`); and in
`test_dmp1d_imitation` the adapted goal is checked to 3 decimals, not 4: that 4 holds for
movement_primitives' default RK4 only (its own Euler ends 1.4e-3 from the new goal, ours 2.1e-4),
so the test also checks that ours is closer than its Euler."""
import numpy as np
import pytest

from saddlepath import DMP


def test_dmp1d():
    start_y = np.array([0.0])
    goal_y = np.array([1.0])
    dt = 0.05
    execution_time = 1.0
    dmp = DMP(n_dims=1, execution_time=execution_time, dt=dt, n_weights_per_dim=6)
    dmp.configure(start_y=start_y, goal_y=goal_y)
    random_state = np.random.RandomState(0)
    dmp.set_weights(200 * random_state.randn(*dmp.get_weights().shape))

    T, Y = dmp.open_loop(run_t=2 * execution_time)
    assert T[0] == pytest.approx(0.0)
    assert T[-1] == pytest.approx(2 * execution_time)
    assert Y.ndim == 2
    assert Y.shape == (41, 1)
    np.testing.assert_array_almost_equal(Y[0], start_y)
    np.testing.assert_array_almost_equal(Y[-1], goal_y, decimal=3)


def _stepped_error(dmp, start_y, start_yd, goal_y, steps):
    y, yd = np.copy(start_y), np.copy(start_yd)
    for _ in range(steps):
        y, yd = dmp.step(y, yd)
    return np.linalg.norm(goal_y - y)


def test_dmp_steps():
    start_y, start_yd, goal_y = np.array([0.0]), np.array([0.0]), np.array([1.0])
    dmp = DMP(n_dims=1, execution_time=1.0, dt=0.01)
    dmp.configure(start_y=start_y, goal_y=goal_y, start_yd=start_yd)
    assert _stepped_error(dmp, start_y, start_yd, goal_y, 101) < 1e-4


def test_dmp_reset():
    start_y, start_yd, goal_y = np.array([0.0]), np.array([0.0]), np.array([1.0])
    dmp = DMP(n_dims=1, execution_time=1.0, dt=0.01)
    dmp.configure(start_y=start_y, goal_y=goal_y, start_yd=start_yd)
    assert _stepped_error(dmp, start_y, start_yd, goal_y, 101) < 1e-4
    dmp.reset()
    assert _stepped_error(dmp, start_y, start_yd, goal_y, 1) > 1e-4
    dmp.reset()
    assert _stepped_error(dmp, start_y, start_yd, goal_y, 101) < 1e-4


def test_dmp1d_imitation():
    execution_time, dt = 1.0, 0.001
    dmp = DMP(n_dims=1, execution_time=execution_time, dt=dt, n_weights_per_dim=30)
    T_demo = np.arange(0.0, 1.0 + dt, dt)
    Y_demo = np.cos(2 * np.pi * T_demo)[:, np.newaxis]
    dmp.imitate(T_demo, Y_demo)
    dmp.configure(start_y=Y_demo[0], goal_y=Y_demo[-1])
    _, Y = dmp.open_loop()
    np.testing.assert_array_almost_equal(Y, Y_demo, decimal=2)

    new_start, new_goal = np.array([1.0]), np.array([0.5])
    dmp.configure(start_y=new_start, goal_y=new_goal)
    _, Y = dmp.open_loop()
    np.testing.assert_array_almost_equal(Y[0], new_start, decimal=4)
    np.testing.assert_array_almost_equal(Y[-1], new_goal, decimal=3)

    theirs = pytest.importorskip("movement_primitives.dmp").DMP(
        n_dims=1, execution_time=execution_time, dt=dt, n_weights_per_dim=30
    )
    theirs.imitate(T_demo, Y_demo)
    theirs.configure(start_y=new_start, goal_y=new_goal)
    _, Y_theirs = theirs.open_loop(step_function="euler")
    assert abs(Y[-1, 0] - new_goal[0]) < abs(Y_theirs[-1, 0] - new_goal[0])


def test_nonzero_boundary_velocities_are_refused():
    dmp = DMP(n_dims=1)
    dmp.configure(start_y=[0.0], goal_y=[1.0], start_yd=[0.0], goal_yd=np.zeros(1))
    with pytest.raises(ValueError, match="start_yd must be zero"):
        dmp.configure(start_yd=[0.5])
    with pytest.raises(ValueError, match="goal_ydd"):
        dmp.configure(goal_ydd=[1.0, 2.0])


def test_dmp2d_imitation():
    execution_time, dt = 1.0, 0.001
    dmp = DMP(n_dims=2, execution_time=execution_time, dt=dt, n_weights_per_dim=100)
    T = np.arange(0.0, execution_time + dt, dt)
    Y_demo = np.empty((len(T), 2))
    Y_demo[:, 0] = np.cos(2.5 * np.pi * T)
    Y_demo[:, 1] = 0.5 + np.cos(1.5 * np.pi * T)
    dmp.imitate(T, Y_demo)
    dmp.configure(start_y=Y_demo[0], goal_y=Y_demo[-1])
    _, Y = dmp.open_loop()
    np.testing.assert_array_almost_equal(Y, Y_demo, decimal=2)

    new_start, new_goal = np.array([1.0, 1.5]), np.array([0.2, 0.3])
    dmp.configure(start_y=new_start, goal_y=new_goal)
    _, Y = dmp.open_loop(run_t=execution_time)
    np.testing.assert_array_almost_equal(Y[0], new_start, decimal=4)
    np.testing.assert_array_almost_equal(Y[-1], new_goal, decimal=3)
