"""A branching movement, Saddlepath's Network against two movement_primitives DMPs, in one run.

    python branches.py [--repeats N]

The movement is a Y: one straight first half, then up or down (1001 samples over 1 s each).
movement_primitives has no branches: its users learn one DMP per route and run the one they
want. Saddlepath learns one ``Network`` (a stem of 5 saddles, two arms of 5) from both
demonstrations in one least-squares problem and picks the arm at run time (each route run
steered as learning steers it, ``open_loop(route=...)``, or decided by a bias of its own). For
each side this prints the median time of learning both routes and running both (N runs), the
largest distance of each run from its demonstration at the run's samples, and how far the two
runs of a side part before the branch (half-way), where the demonstrations agree. Needs numpy,
movement_primitives and the saddlepath wheel installed.
"""
import argparse

import numpy as np
from movement_primitives.dmp import DMP as MpDMP

import saddlepath
from compare import median_seconds

STEM, ARM = 5, 5
UP = list(range(STEM + ARM))
DOWN = list(range(STEM)) + list(range(STEM + ARM, STEM + 2 * ARM))
EDGES = (
    [(i - 1, i) for i in range(1, STEM + ARM)]
    + [(STEM - 1, STEM + ARM)]
    + [(i - 1, i) for i in range(STEM + ARM + 1, STEM + 2 * ARM)]
)


def demonstrations():
    T = np.linspace(0.0, 1.0, 1001)
    u = np.clip(2.0 * (T - 0.5), 0.0, None)
    x = np.where(T <= 0.5, 2.0 * T, 1.0 + u)
    return [(T, np.column_stack([x, side * u**2])) for side in (1.0, -1.0)]


def network_runs(demos, decided=False):
    net = saddlepath.Network(2, STEM + 2 * ARM, EDGES)
    net.imitate([UP, DOWN], [T for T, _ in demos], [Y for _, Y in demos])
    if decided:
        # A decision unlike learning's steering: bias 0.5 from the branch saddle's 0.5, 20 steps.
        arms = [(STEM, 0.5, 20, 0.5), (STEM + ARM, 0.5, 20, 0.5)]
        return [net.open_loop(decisions=[arm]) for arm in arms]
    return [net.open_loop(route=route) for route in (UP, DOWN)]


def dmp_runs(demos, weights):
    runs = []
    for T, Y in demos:
        dmp = MpDMP(n_dims=2, execution_time=1.0, dt=0.01, n_weights_per_dim=weights)
        dmp.imitate(T, Y)
        dmp.configure(start_y=Y[0], goal_y=Y[-1])
        runs.append(dmp.open_loop())
    return runs


def largest_error(demo, run):
    (T, Y), (T2, Y2) = demo, run
    return max(np.max(np.abs(Y2[:, d] - np.interp(T2, T, Y[:, d]))) for d in range(2))


def stem_gap(runs):
    (T, Y1), (_, Y2) = runs
    before = T <= 0.45
    return float(np.max(np.abs(Y1[before] - Y2[before])))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=11)
    args = parser.parse_args()
    demos = demonstrations()
    sides = [
        ("saddlepath Network (15 saddles), routes replayed", lambda: network_runs(demos)),
        ("saddlepath Network, decided by another bias", lambda: network_runs(demos, True)),
        ("movement_primitives, 2 DMPs x 10 weights", lambda: dmp_runs(demos, 10)),
        ("movement_primitives, 2 DMPs x 15 weights", lambda: dmp_runs(demos, 15)),
    ]
    print("| | learn both + run both | largest error up / down | runs apart before the branch |")
    print("|---|---|---|---|")
    for name, f in sides:
        runs = f()  # warm up, and the runs measured
        seconds = median_seconds(f, args.repeats)
        errors = [largest_error(d, r) for d, r in zip(demos, runs)]
        print(
            f"| {name} | {seconds * 1e3:.2f} ms | {errors[0]:.2e} / {errors[1]:.2e} "
            f"| {stem_gap(runs):.1e} |"
        )


if __name__ == "__main__":
    main()
