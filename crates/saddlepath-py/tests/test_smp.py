"""saddlepath.SMP: designed timing, holds, stepping = the batch run, topology."""
import numpy as np
import pytest

import saddlepath
from conftest import largest_error


def test_auto_dwell_shares_the_execution_time():
    smp = saddlepath.SMP(2, execution_time=1.0, dt=0.01, n_saddles=10)
    dwells = np.array(smp.dwell_times())
    np.testing.assert_allclose(dwells[:-1], 0.1, rtol=0.05)
    entries = [s["enter_s"] for s in smp.timing()]
    assert all(e is not None for e in entries)
    assert entries == sorted(entries)


def test_per_saddle_dwell():
    want = [0.3, 0.1, 0.2, 0.15, 0.25]
    smp = saddlepath.SMP(1, execution_time=1.2, dt=0.005, n_saddles=5, dwell=want)
    np.testing.assert_allclose(smp.dwell_times()[:-1], want[:-1], rtol=0.05)


def test_step_is_the_batch_run(demo):
    T, Y = demo
    smp = saddlepath.SMP(2, n_saddles=10)
    smp.imitate(T, Y)
    T2, Y2 = smp.open_loop()
    y, yd = smp.start_y, np.zeros(2)
    stepped = [y]
    for _ in range(len(T2) - 1):
        y, yd = smp.step(y, yd)
        stepped.append(y)
    np.testing.assert_array_equal(np.array(stepped), Y2)
    acts = smp.open_loop_activations()
    assert acts.shape == (len(T2) - 1, 10)
    np.testing.assert_array_equal(smp.activations, acts[-1])


def test_imitation_follows_the_demonstration(demo):
    T, Y = demo
    smp = saddlepath.SMP(2, n_saddles=10)
    smp.imitate(T, Y)
    assert largest_error(T, Y, *smp.open_loop()) < 0.02


def test_hold_keeps_the_saddle_and_release_moves_on():
    smp = saddlepath.SMP(1, execution_time=1.0, dt=0.01, n_saddles=5)
    smp.set_weights(np.arange(5, dtype=float))
    smp.configure(start_y=[0.0], goal_y=[1.0])
    y, yd = np.zeros(1), np.zeros(1)
    for _ in range(30):
        y, yd = smp.step(y, yd)
    held = smp.active_saddle
    smp.hold(held)
    assert smp.held == held
    for _ in range(100):
        y, yd = smp.step(y, yd)
        assert smp.active_saddle == held
    smp.release()
    assert smp.held is None
    for _ in range(40):
        y, yd = smp.step(y, yd)
    assert smp.active_saddle != held


def test_cycle_topology_wraps_around():
    smp = saddlepath.SMP(1, n_saddles=4, topology="cycle")
    assert smp.topology == "cycle"
    assert smp.successor(3) == 0
    chain = saddlepath.SMP(1, n_saddles=4)
    assert chain.topology == "chain"
    assert chain.successor(3) is None


def test_reset_restarts_the_channel():
    smp = saddlepath.SMP(1, n_saddles=4)
    smp.set_weights(np.ones(4))
    first = [smp.step(np.zeros(1), np.zeros(1))[0] for _ in range(20)]
    smp.reset()
    again = [smp.step(np.zeros(1), np.zeros(1))[0] for _ in range(20)]
    np.testing.assert_array_equal(np.array(first), np.array(again))


def test_bad_hold_index():
    smp = saddlepath.SMP(1, n_saddles=4)
    for bad in (-1, 4):
        with pytest.raises(ValueError, match="saddle index"):
            smp.hold(bad)


def test_paper_module():
    assert "circle" in saddlepath.paper.presets()
    T, Y, goal = saddlepath.paper.preset("circle")
    assert Y.shape == (77, 2) and T.shape == (77,) and goal.shape == (2,)
    w = saddlepath.paper.learn_reference("smp", "circle", 10)
    assert w.shape == (2, 10)
    cost = saddlepath.paper.script_cost("smp", w, "circle")
    table = saddlepath.paper.fig4_table("circle", 10)
    assert cost["total"] == pytest.approx(table["smp"]["learned"]["total"])
    assert table["smp"]["learned"]["total"] < table["smp"]["zero"]["total"]
    assert table["dmp"]["learned"]["total"] < table["dmp"]["zero"]["total"]
    dmp = saddlepath.paper.dmp(2, 10)
    assert dmp.variant == "paper" and dmp.execution_time_ == pytest.approx(10.0)
    smp = saddlepath.paper.smp(2, 10)
    assert smp.gains == (4.0, 1.0) and smp.execution_time_ == pytest.approx(10.0)
