"""Bad input raises ValueError or TypeError with a clear message; nothing crashes."""
import numpy as np
import pytest

from saddlepath import DMP, SMP


@pytest.mark.parametrize("cls", [DMP, SMP])
def test_bad_constructor_arguments(cls):
    k = "n_weights_per_dim" if cls is DMP else "n_saddles"
    with pytest.raises(ValueError, match="n_dims"):
        cls(0)
    with pytest.raises(ValueError, match=k):
        cls(2, **{k: -3})
    with pytest.raises(ValueError, match="dt"):
        cls(2, dt=-0.01)
    with pytest.raises(ValueError, match="dt"):
        cls(2, dt=float("nan"))
    with pytest.raises(ValueError, match="execution_time"):
        cls(2, execution_time=0.0)
    with pytest.raises(TypeError):
        cls("two")


@pytest.mark.parametrize("cls", [DMP, SMP])
def test_bad_demonstrations(cls):
    m = cls(2)
    T = np.linspace(0.0, 1.0, 50)
    Y = np.column_stack([T, T**2])
    with pytest.raises(ValueError, match="shape"):
        m.imitate(T, Y[:, :1])
    with pytest.raises(ValueError, match="shape"):
        m.imitate(T[:-1], Y)
    bad = Y.copy()
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        m.imitate(T, bad)
    with pytest.raises(ValueError, match="increase"):
        m.imitate(T[::-1], Y)
    with pytest.raises(TypeError, match="array of numbers"):
        m.imitate(None, Y)
    with pytest.raises(TypeError, match="array of numbers"):
        m.imitate("T", Y)
    with pytest.raises(TypeError, match="array of numbers"):
        m.imitate(T, {"a": 1})
    # Lists are arrays too.
    m.imitate(list(T), Y.tolist())


@pytest.mark.parametrize("cls", [DMP, SMP])
def test_bad_step_and_weights(cls):
    m = cls(2)
    with pytest.raises(ValueError, match="last_y"):
        m.step(np.zeros(3), np.zeros(2))
    with pytest.raises(ValueError, match="non-finite"):
        m.step(np.array([np.inf, 0.0]), np.zeros(2))
    with pytest.raises(TypeError):
        m.step(None, np.zeros(2))
    with pytest.raises(ValueError, match="weights"):
        m.set_weights(np.zeros(7))
    with pytest.raises(ValueError, match="non-finite"):
        m.set_weights(np.full(m.n_weights, np.nan))
    with pytest.raises(ValueError, match="goal_y"):
        m.configure(goal_y=[np.nan, 0.0])


def test_divergence_is_an_error_not_a_crash():
    m = DMP(1, dt=0.01, int_dt=0.01, execution_time=0.01)
    m.set_weights(np.full(10, 1e300))
    m.configure(start_y=[0.0], goal_y=[1.0])
    with pytest.raises(ValueError, match="diverged"):
        m.open_loop()


def test_bad_paper_arguments():
    from saddlepath import paper

    with pytest.raises(ValueError, match="unknown preset"):
        paper.preset("square")
    with pytest.raises(ValueError, match="dmp or smp"):
        paper.fig4_table("circle", 10) and paper.script_cost("promp", np.zeros(20))
    with pytest.raises(ValueError, match="n_weights"):
        paper.fig4_table("circle", 0)


def test_unreachable_dwell_is_a_value_error():
    with pytest.raises(ValueError, match="dwell"):
        SMP(1, execution_time=1.0, dt=0.01, n_saddles=5, dwell=[0.001] * 5)
    with pytest.raises(ValueError, match="dwell"):
        SMP(1, n_saddles=5, dwell="sometimes")
