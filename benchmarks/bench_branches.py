"""Benchmark (not a test): every inverse solution of a wrist-partitioned arm for many poses.

    python benchmarks/bench_branches.py [--poses 10000] [--repeat 5]

Reports, for the shipped FANUC-200iB and PUMA 560, the best of ``--repeat`` runs of

* ``candidates`` — the closed form alone (all 8 slots, unchecked);
* ``solve``      — the closed form, every solution checked by forward kinematics against the
                   pose (1e-9 mm / rad) and Newton-polished where needed (kinacc.solve.wrist.solve);
* ``follow``     — the branch of the file followed through the poses of its motion on a grid
                   of that many samples (closed form at every sample + matching + checks);
* ``analyse``    — the whole pipeline (positions, rates, accelerations, Adams-style) on the
                   same grid, for reference (its budget is a separate issue).

Poses: seeded random configurations' poses (they have 2–8 real solutions) for candidates and
solve; the motion's own poses for follow and analyse.
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from kinacc import wrist  # noqa: E402
from kinacc.analysis import analyse, problem_for  # noqa: E402
from kinacc.input.loader import load  # noqa: E402
from kinacc.solve.tracking import follow_wrist  # noqa: E402


def best_of(repeat, function):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        value = function()
        times.append(time.perf_counter() - start)
    return min(times), value


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=10_000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    n = args.poses
    print(f"{n} poses, best of {args.repeat} runs (µs per pose in brackets)")
    for stem in ("fanuc-200ib", "puma560"):
        linkage, motion = load(str(ROOT / "linkages" / f"{stem}.yaml"))
        problem = problem_for(linkage, motion)
        arm = wrist.detect(problem)
        rng = np.random.default_rng(2026)
        poses = wrist.forward(arm, rng.uniform(-np.pi, np.pi, (n, 6)))
        poses = np.concatenate([poses, np.broadcast_to([0.0, 0.0, 0.0, 1.0], (n, 1, 4))], axis=1)
        t_cand, _ = best_of(args.repeat, lambda: wrist.candidates(arm, poses))
        t_solve, (q, valid, _) = best_of(args.repeat, lambda: wrist.solve(arm, poses))
        times = np.linspace(motion.grid.start, motion.grid.stop, n)
        t_follow, _ = best_of(args.repeat, lambda: follow_wrist(problem, motion, times, None,
                                                                motion.branch))
        t_all, _ = best_of(max(1, args.repeat // 2),
                           lambda: analyse(linkage, motion, intervals=n - 1))
        counts = np.bincount(valid.sum(axis=1), minlength=9)
        print(f"{linkage.name}: route {arm.route}; solutions per random pose "
              + ", ".join(f"{k}: {c}" for k, c in enumerate(counts) if c))
        for label, seconds in (("candidates", t_cand), ("solve", t_solve),
                               ("follow", t_follow), ("analyse", t_all)):
            print(f"  {label:<10} {seconds * 1e3:8.1f} ms  [{seconds / n * 1e6:6.2f} µs]")


if __name__ == "__main__":
    main()
