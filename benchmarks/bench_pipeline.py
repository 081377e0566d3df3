"""Benchmark of kinacc's pipeline on every shipped linkage, against Pinocchio and the Robotics Toolbox.

    python benchmarks/bench_pipeline.py             # kinacc only, plus the whole-process timings
    pip install '.[bench]' && python benchmarks/bench_pipeline.py   # with the reference tools

One run prints:
1. the library pipeline on the FANUC motion at 360, 10,000 and 100,000 samples: each stage
   (motion evaluation, position by the closed form + branch tracking, velocity + acceleration
   + Adams-style, both in pieces of ``kinacc.analysis.CHUNK`` samples as ``analyse`` runs
   them) and the total, the median of several repeats, in µs per sample;
2. every shipped linkage: the whole ``analyse`` (position + rates + Adams-style) at 10,000 and
   100,000 samples ("after": the batched Newton continuation of :mod:`kinacc.solve.batch`
   where there is no closed form) against the per-sample continuation it replaced
   (:func:`kinacc.solve.position.follow`, kept as the reference and fallback) on
   ``--before-samples`` samples — in alternating rounds, the ratio the median of the rounds';
3. with the ``bench`` extra: the same jobs through Pinocchio and the Robotics Toolbox — on the
   FANUC their plain per-sample loops (Newton IK, then the rates, one sample at a time), on
   the offset-wrist 6R arm (no closed form) also the fair loops: Newton IK per sample from a
   predictor, rates by stacked solves (``benchmarks/references.py``) — their agreement with
   kinacc (must be ≤ 1e-9) and the ratios, each tool timed in rounds alternating with kinacc's
   largest run, the ratio the median of the rounds' (this kind of shared machine changes
   speed by up to 2× within minutes; a ratio of two separate timings would measure that);
4. whole-process times, interleaved: ``kinacc compare fanuc --format json`` against
   ``python -c "import numpy, yaml, click"``, and ``kinacc --help`` against
   ``python -c "import click"``;
5. the peak memory (max RSS) of ``kinacc solve fanuc --intervals N --format csv`` for
   N = 1,000,000 (with ``--memory``; it takes a few minutes).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

from kinacc.analysis import CHUNK, analyse, problem_for, rates  # noqa: E402
from kinacc.input.catalog import resolve  # noqa: E402
from kinacc.input.loader import load  # noqa: E402
from kinacc.solve.position import prescribe  # noqa: E402
from kinacc.solve.tracking import follow_wrist  # noqa: E402


def median_time(function, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        value = function()
        times.append(time.perf_counter() - start)
    return statistics.median(times), value


def pipeline(linkage, motion, samples, repeats):
    """Per-stage and total times (s) for ``samples`` grid instants."""
    from kinacc.model.motion import TimeGrid

    grid = TimeGrid(motion.grid.start, motion.grid.stop, samples - 1)
    t = grid.times()
    problem = problem_for(linkage, motion)
    stage = {}
    stage["motion"], _ = median_time(lambda: prescribe(problem, motion, t), repeats)
    stage["position"], tracked = median_time(
        lambda: follow_wrist(problem, motion, t, None, motion.branch, chunk=CHUNK), repeats)
    report_t, report_q, _ = tracked

    def rates_in_chunks():  # as analyse() does it
        return [rates(problem, motion, report_t[i:i + CHUNK], report_q[i:i + CHUNK])
                for i in range(0, len(report_t), CHUNK)]

    stage["rates"], _ = median_time(rates_in_chunks, repeats)
    stage["total"], result = median_time(lambda: analyse(linkage, motion, intervals=samples - 1),
                                         repeats)
    return stage, result


def whole_process(rounds):
    kinacc = [sys.executable, "-m", "kinacc.cli"]
    jobs = {
        "kinacc compare fanuc --format json": kinacc + ["compare", "fanuc", "--format", "json"],
        'python -c "import numpy, yaml, click"': [sys.executable, "-c", "import numpy, yaml, click"],
        "kinacc --help": kinacc + ["--help"],
        'python -c "import click"': [sys.executable, "-c", "import click"],
    }
    times = {name: [] for name in jobs}
    for _ in range(rounds):  # interleaved, so that machine load affects all alike
        for name, command in jobs.items():
            start = time.perf_counter()
            subprocess.run(command, check=True, stdout=subprocess.DEVNULL, cwd="/tmp")
            times[name].append(time.perf_counter() - start)
    return {name: statistics.median(values) for name, values in times.items()}


def peak_memory(intervals):
    code = ("import resource, subprocess, sys; "
            f"subprocess.run([sys.executable, '-m', 'kinacc.cli', 'solve', 'fanuc', '--intervals', "
            f"'{intervals}', '--format', 'csv', '--quiet'], check=True, stdout=subprocess.DEVNULL); "
            "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
    start = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    return int(out.stdout.strip()) * 1024, time.perf_counter() - start


#: The shipped linkages of section 2, as ``kinacc examples`` names them.
LINKAGES = ("fanuc", "offset-wrist-6r", "six-bar", "bennett", "slider-crank", "planar-four-bar",
            "spherical-four-bar", "redundant-7r", "planar-3rpr", "rssr", "double-wishbone",
            "stewart-gough")


def per_sample(linkage, motion, samples):
    """The whole ``analyse`` with the position stage of before the batched continuation: the
    per-sample Newton continuation (the rates stage as now)."""
    import kinacc.analysis as analysis
    from kinacc.solve.position import follow

    batched = analysis.follow
    analysis.follow = follow
    try:
        return analyse(linkage, motion, intervals=samples - 1)
    finally:
        analysis.follow = batched


def every_linkage(sizes, before_samples, rounds):
    """Section 2: µs/sample of ``analyse`` at ``sizes`` and of the per-sample path at
    ``before_samples``, in alternating rounds; the per-sample path is skipped where the
    closed form applies (it was never used there)."""
    from kinacc.solve import wrist

    rows = {}
    for name in LINKAGES:
        linkage, motion = load(resolve(name))
        closed = wrist.detect(problem_for(linkage, motion)) is not None
        after = {n: [] for n in sizes}
        cpu = {n: [] for n in sizes}
        before = []
        for _ in range(rounds):
            if not closed:
                seconds, old = median_time(lambda: per_sample(linkage, motion, before_samples), 1)
                before.append(seconds / before_samples)
            for n in sizes:
                start = time.process_time()
                seconds, new = median_time(lambda: analyse(linkage, motion, intervals=n - 1), 1)
                cpu[n].append((time.process_time() - start) / n)
                after[n].append(seconds / n)
        agreement = None
        if not closed:  # the same grid both ways
            new = analyse(linkage, motion, intervals=before_samples - 1)
            agreement = max(float(np.max(np.abs(getattr(new, k) - getattr(old, k)))
                                  / max(1.0, float(np.max(np.abs(getattr(old, k))))))
                            for k in ("q", "qd", "qdd"))
        rows[name] = {"after": {n: statistics.median(v) for n, v in after.items()},
                      "cpu": {n: statistics.median(v) for n, v in cpu.items()},
                      "before": statistics.median(before) if before else None,
                      "ratio": (statistics.median(b / a for b, a in zip(before, after[max(sizes)]))
                                if before else None),
                      "agreement": agreement, "closed": closed}
    return rows


def references(name, runs, samples, largest, rounds):
    """The reference tools ``runs`` (label, function, module) on ``samples`` instants of the
    shipped linkage ``name``, against kinacc's whole pipeline on ``largest`` — timed in
    alternating rounds, so that a change of the machine's speed (shared hosts vary by 2×
    within minutes) affects both sides of each ratio alike; the ratio is the median of the
    rounds'. None where the package is missing."""
    linkage, motion = load(resolve(name))
    t = np.linspace(motion.grid.start, motion.grid.stop, samples)
    result = analyse(linkage, motion, at=t)
    problem = problem_for(linkage, motion)
    prescribed = prescribe(problem, motion, t)
    out = {}
    for label, run, module in runs:
        try:
            __import__(module)
        except ImportError:
            out[label] = None
            continue
        theirs, ours = [], []
        for _ in range(rounds):
            seconds, (Q, QD, QDD) = median_time(lambda: run(linkage, prescribed, result.q[0]), 1)
            theirs.append(seconds / samples)
            seconds, _ = median_time(lambda: analyse(linkage, motion, intervals=largest - 1), 1)
            ours.append(seconds / largest)
        error = max(float(np.max(np.abs(Q - result.q))), float(np.max(np.abs(QD - result.qd))),
                    float(np.max(np.abs(QDD - result.qdd))))
        ratio = statistics.median(a / b for a, b in zip(theirs, ours))
        out[label] = (statistics.median(theirs), statistics.median(ours), ratio, error)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[360, 10_000, 100_000])
    parser.add_argument("--reference-samples", type=int, default=2_000)
    parser.add_argument("--reference-rounds", type=int, default=5,
                        help="alternating rounds of each reference tool and kinacc")
    parser.add_argument("--linkage-rounds", type=int, default=3,
                        help="alternating rounds of section 2")
    parser.add_argument("--before-samples", type=int, default=500,
                        help="samples of the per-sample path in section 2")
    parser.add_argument("--rounds", type=int, default=10, help="whole-process repeats")
    parser.add_argument("--memory", action="store_true", help="also measure 1,000,000 samples")
    parser.add_argument("--sections", type=int, nargs="+", default=[1, 2, 3, 4],
                        help="which of the sections 1-4 to run (5 with --memory)")
    args = parser.parse_args()

    linkage, motion = load(resolve("fanuc"))
    print(f"machine: {os.cpu_count()} cores; numpy {np.__version__}; python {sys.version.split()[0]}")
    if 1 in args.sections:
        print("\n1. kinacc library pipeline, FANUC motion (median; µs per sample)")
        print(f"{'samples':>9} {'motion':>9} {'position':>9} {'rates':>9} {'total':>9}")
        for n in args.sizes:
            repeats = 7 if n <= 10_000 else 3
            stage, _ = pipeline(linkage, motion, n, repeats)
            print(f"{n:>9} " + " ".join(f"{stage[k] / n * 1e6:>9.2f}"
                                        for k in ("motion", "position", "rates", "total")))

    largest = max(args.sizes)
    sizes = [n for n in args.sizes if n >= 10_000] or [largest]
    if 2 in args.sections:
        print(f"\n2. every shipped linkage: analyse (position + rates + Adams-style), µs per sample "
              f"(median of {args.linkage_rounds} alternating rounds); before = the per-sample "
              f"continuation on {args.before_samples} samples")
        print("   (after: wall-clock, and in brackets the process's CPU time, which a shared machine's "
              "other load inflates less)")
        print(f"{'linkage':>20} " + " ".join(f"{f'after {n}':>17}" for n in sizes)
              + f" {'before':>9} {'before/after':>13}  max |Δ| / max(1, |x|) of q, q̇, q̈")
        for name, row in every_linkage(sizes, args.before_samples, args.linkage_rounds).items():
            after = " ".join(f"{row['after'][n] * 1e6:>9.2f} ({row['cpu'][n] * 1e6:5.2f})"
                             for n in sizes)
            if row["closed"]:
                print(f"{name:>20} {after} {'(closed form)':>23}")
            else:
                print(f"{name:>20} {after} {row['before'] * 1e6:>9.1f} {row['ratio']:>12.0f}×  "
                      f"{row['agreement']:.1e}")

    import references as ref

    if 3 in args.sections:
        plain = (("Pinocchio (Newton IK loop)", ref.run_pinocchio, "pinocchio"),
                 ("Robotics Toolbox (compiled ETS)", ref.run_rtb, "roboticstoolbox"))
        fair = (("Pinocchio (predictor, batched rates)", ref.run_pinocchio_batched, "pinocchio"),
                ("Robotics Toolbox (ik_NR, predictor, batched rates)", ref.run_rtb_batched,
                 "roboticstoolbox"))
        print(f"\n3. reference tools ({args.reference_samples} samples), in "
              f"{args.reference_rounds} rounds alternating with kinacc at {largest} samples (medians)")
        for name, runs in (("fanuc", plain), ("offset-wrist-6r", plain + fair)):
            print(f"   {name}:")
            for label, value in references(name, runs, args.reference_samples, largest,
                                           args.reference_rounds).items():
                if value is None:
                    print(f"      {label}: not installed (pip install '.[bench]')")
                    continue
                theirs, ours, ratio, error = value
                verdict = "agree" if error <= 1e-9 else "DISAGREE"
                print(f"      {label}: {theirs * 1e6:8.1f} µs/sample (kinacc {ours * 1e6:.2f}); "
                      f"max |Δq, Δq̇, Δq̈| = {error:.1e} ({verdict}); kinacc is {ratio:.1f}× faster")

    import kinacc

    if 4 in args.sections:
        source = Path(kinacc.__file__).resolve().parent
        install = ("an editable install or the checkout itself: setuptools' editable finder adds "
                   "~1 ms per imported module; the README's `pip install .` makes a regular one"
                   if source.is_relative_to(ROOT) else "a regular install")
        print(f"\n4. whole process (median of {args.rounds}, interleaved); kinacc from {source} "
              f"({install})")
        timed = whole_process(args.rounds)
        for name, seconds in timed.items():
            print(f"   {seconds * 1e3:7.1f} ms  {name}")
        keys = list(timed)
        print(f"   ratios: compare/imports = {timed[keys[0]] / timed[keys[1]]:.2f} (target ≤ 1.5); "
              f"help/click = {timed[keys[2]] / timed[keys[3]]:.2f} (target ≤ 1.5)")

    if args.memory:
        rss, seconds = peak_memory(1_000_000)
        print(f"\n5. peak memory, 1,000,000 samples: {rss / 2**20:.0f} MiB ({seconds:.0f} s)")


if __name__ == "__main__":
    main()
