#!/usr/bin/env python3
"""Pose learning and rollout: saddlepath against movement_primitives' CartesianDMP, in one run.

    target/python-venv/bin/python tools/pose-vs-movement-primitives.py [--repeats N] [--bin PATH]

The demonstration is the one of the `pose_pipeline` benchmark case (`pose_demonstration` in
crates/saddlepath-cli/src/bench.rs): 1001 samples of a smooth 3-D move about 0.4 long with a
quarter turn about z (minimum-jerk progress s, position (0.35 s, 0.15 sin(pi s), 0.2 s^2),
orientation R_z(pi s / 2) * R(0.3, -0.2, 0)), written here to a pose CSV.

movement_primitives: CartesianDMP(execution_time=1, dt=0.001, n_weights_per_dim=50), `imitate`
then `configure` and `open_loop`, each timed (median of N runs). Saddlepath, K = 50, the rollout
fit (`--method rollout-fit`) with the default timing: the in-process median of
`saddlepath bench --case pose_pipeline` (activations, learning and rollout, for the DMP and the
SMP), and the wall time of one `saddlepath rollout --pose ... --format json` process (start-up,
reading the file and writing the JSON included). Both accuracies are the largest time-aligned
errors against the demonstration: position (also over the path's size) and orientation (rad).

Needs numpy and movement_primitives (with pytransform3d), as in the virtual environment
`cargo xtask test` makes at target/python-venv, and a release build of the command
(`cargo build --release -p saddlepath-cli`, the default --bin).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
from movement_primitives.dmp import CartesianDMP

KERNELS = 50
SAMPLES = 1001


def qmul(a, b):
    """Hamilton products of quaternions (w, x, y, z), row by row."""
    aw, ax, ay, az = np.moveaxis(np.atleast_2d(a), -1, 0)
    bw, bx, by, bz = np.moveaxis(np.atleast_2d(b), -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def from_rotation_vector(r):
    r = np.atleast_2d(r)
    angle = np.linalg.norm(r, axis=1)
    safe = np.where(angle == 0.0, 1.0, angle)
    scale = np.where(angle == 0.0, 0.5, np.sin(0.5 * angle) / safe)
    return np.column_stack([np.cos(0.5 * angle), r * scale[:, None]])


def demonstration():
    u = np.linspace(0.0, 1.0, SAMPLES)
    s = u**3 * (10.0 - 15.0 * u + 6.0 * u * u)
    position = np.column_stack([0.35 * s, 0.15 * np.sin(np.pi * s), 0.2 * s * s])
    tilt = from_rotation_vector([0.3, -0.2, 0.0])
    turn = from_rotation_vector(np.column_stack([0 * s, 0 * s, 0.5 * np.pi * s]))
    orientation = qmul(turn, np.repeat(tilt, SAMPLES, axis=0))
    return u, np.hstack([position, orientation])


def errors(Y, demo):
    """Largest position error, the same over the path's size, largest angle (rad)."""
    position = np.linalg.norm(Y[:, :3] - demo[:, :3], axis=1).max()
    size = np.linalg.norm(demo[:, :3] - demo[0, :3], axis=1).max()
    q = Y[:, 3:] / np.linalg.norm(Y[:, 3:], axis=1)[:, None]
    dots = np.abs(np.sum(q * demo[:, 3:], axis=1)).clip(0.0, 1.0)
    return position, position / size, (2.0 * np.arccos(dots)).max()


def median_seconds(f, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def movement_primitives(T, Y, repeats):
    def make():
        return CartesianDMP(execution_time=1.0, dt=0.001, n_weights_per_dim=KERNELS)

    imitate = median_seconds(lambda: make().imitate(T, Y), repeats)
    dmp = make()
    dmp.imitate(T, Y)
    dmp.configure(start_y=Y[0], goal_y=Y[-1])
    open_loop = median_seconds(dmp.open_loop, repeats)
    _, out = dmp.open_loop()
    return imitate, open_loop, errors(out, Y)


def ours(binary, csv_path, repeats):
    out = subprocess.run(
        [binary, "bench", "--case", "pose_pipeline", "--kernels", str(KERNELS), "--format", "json"],
        check=True, capture_output=True, text=True,
    )
    report = json.loads(out.stdout)
    medians = {r["model"]: r["median_ns"] * 1e-9 for r in report["results"]}
    accuracy, wall = {}, {}
    for model in ["dmp", "smp"]:
        command = [
            binary, "rollout", "--model", model, "--pose", "--input", csv_path, "--learn",
            "--method", "rollout-fit", "-k", str(KERNELS), "--format", "json",
        ]
        wall[model] = median_seconds(
            lambda: subprocess.run(command, check=True, capture_output=True), repeats
        )
        run = json.loads(subprocess.run(command, check=True, capture_output=True, text=True).stdout)
        Y = np.column_stack([run[k] for k in ["x", "y", "z", "qw", "qx", "qy", "qz"]])
        accuracy[model] = Y
    return medians, wall, accuracy, report["machine"]


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--bin", default=os.path.join(here, "..", "target", "release", "saddlepath"))
    args = parser.parse_args()
    T, Y = demonstration()
    with tempfile.TemporaryDirectory() as tmp:
        csv_path = os.path.join(tmp, "quarter-turn.csv")
        with open(csv_path, "w") as f:
            f.write("x,y,z,qw,qx,qy,qz\n")
            for row in Y:
                f.write(",".join(repr(float(v)) for v in row) + "\n")
        medians, wall, runs, machine = ours(args.bin, csv_path, args.repeats)
    imitate, open_loop, mp_errors = movement_primitives(T, Y, args.repeats)
    mp_total = imitate + open_loop
    print(f"machine: {machine['cpu']}, {machine['cores']} cores, {machine['vector_unit']}; "
          f"medians of {args.repeats} runs; K = {KERNELS}, {SAMPLES} samples")
    print(f"movement_primitives CartesianDMP: imitate {imitate * 1e3:.1f} ms + open_loop "
          f"{open_loop * 1e3:.1f} ms = {mp_total * 1e3:.1f} ms; largest errors: position "
          f"{mp_errors[0]:.3e} ({mp_errors[1]:.3e} of the size), orientation {mp_errors[2]:.3e} rad")
    for model in ["dmp", "smp"]:
        e = errors(runs[model], Y)
        print(f"saddlepath {model.upper()} (rollout fit): learning + rollout {medians[model] * 1e3:.2f} ms "
              f"in process ({mp_total / medians[model]:.0f}x faster), {wall[model] * 1e3:.1f} ms as a "
              f"whole command ({mp_total / wall[model]:.0f}x); largest errors: position {e[0]:.3e} "
              f"({e[1]:.3e} of the size), orientation {e[2]:.3e} rad")
    return 0


if __name__ == "__main__":
    sys.exit(main())
