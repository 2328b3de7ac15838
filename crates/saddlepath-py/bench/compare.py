"""Saddlepath and movement_primitives side by side, in one run on one machine.

    python compare.py [--repeats N]

Times (medians of N runs) the imitation of a 1000-sample 2-D demonstration with K = 10 weights
per dimension followed by the open loop, and a loop of 1000 ``step()`` calls, for
``saddlepath.DMP`` and movement_primitives' ``DMP`` (its defaults: RK4 in Cython), and prints
each median and the ratio. Needs numpy, movement_primitives and the saddlepath wheel installed.
"""
import argparse
import statistics
import time

import numpy as np
from movement_primitives.dmp import DMP as MpDMP

import saddlepath


def demonstration():
    T = np.linspace(0.0, 1.0, 1000)
    Y = np.column_stack([0.5 * np.cos(2.0 * np.pi * T), np.sin(np.pi * T) ** 2])
    return T, Y


def imitate_and_open_loop(cls, T, Y):
    dmp = cls(n_dims=2, execution_time=1.0, dt=0.01, n_weights_per_dim=10)
    dmp.imitate(T, Y)
    dmp.configure(start_y=Y[0], goal_y=Y[-1])
    return dmp.open_loop()


def step_loop(dmp, start):
    y, yd = start.copy(), np.zeros(2)
    for _ in range(1000):
        y, yd = dmp.step(y, yd)
    return y


def median_seconds(f, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=21)
    args = parser.parse_args()
    T, Y = demonstration()
    rows = []
    for name, cls in (("saddlepath", saddlepath.DMP), ("movement_primitives", MpDMP)):
        imitate_and_open_loop(cls, T, Y)  # warm up
        t_imitate = median_seconds(lambda: imitate_and_open_loop(cls, T, Y), args.repeats)
        dmp = cls(n_dims=2, execution_time=1.0, dt=0.01, n_weights_per_dim=10)
        dmp.imitate(T, Y)
        dmp.configure(start_y=Y[0], goal_y=Y[-1])

        def steps():
            dmp.reset()
            step_loop(dmp, Y[0])

        t_steps = median_seconds(steps, max(3, args.repeats // 3))
        rows.append((name, t_imitate, t_steps / 1000))
    (_, sp_imitate, sp_step), (_, mp_imitate, mp_step) = rows
    print(f"{'':22}{'imitate + open_loop':>22}{'step() a call':>18}")
    for name, t_imitate, t_step in rows:
        print(f"{name:22}{t_imitate * 1e3:19.3f} ms{t_step * 1e6:15.2f} us")
    print(f"{'ratio':22}{mp_imitate / sp_imitate:20.0f} x{mp_step / sp_step:16.0f} x")


if __name__ == "__main__":
    main()
