"""Benchmark of the output paths (issue 14): CSV and JSON writing, whole process, interleaved.

    python benchmarks/bench_output.py                          # this checkout
    git archive main | tar -x -C /tmp/kinacc-main
    python benchmarks/bench_output.py --before /tmp/kinacc-main  # against another source tree

One run prints, for ``kinacc solve fanuc --intervals N-1 --format csv|json`` (N samples,
stdout to /dev/null) and the analysis alone (``--format json --at 0`` would not follow the
grid, so the analysis is timed by a small script that consumes ``analyse_chunks``):

* the median wall time of several rounds, each round running every variant once, in turn
  (the shared machine changes speed within minutes; interleaving makes the ratios fair);
* µs per CSV row (N × pairs rows) and per JSON sample, whole process;
* with ``--before``, the ratio before / after of each command;
* ``kinacc solve fanuc --intervals 20000`` (its default table) against the analysis alone;
* start-up: ``kinacc compare fanuc --format json`` against ``python -c "import numpy, yaml,
  click"``;
* with ``--memory``, the peak memory (max RSS, ``/usr/bin/time -v``) of the 1,000,000-sample
  commands of issue 14: ``compare`` (summary), ``check``, ``solve --plot``, ``solve``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

ANALYSIS = """
import sys
from kinacc.analysis import analyse_chunks, load
linkage, motion = load("fanuc")
for piece in analyse_chunks(linkage, motion, intervals=int(sys.argv[1])):
    piece.condition  # JSON writes it: part of what the analysis costs a JSON run
"""


def run(tree, args, stdout=subprocess.DEVNULL) -> float:
    """Wall time (s) of ``python -m kinacc ARGS`` (or ``python -c`` code) with ``tree`` first
    on the path."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    start = time.perf_counter()
    subprocess.run([sys.executable, *args], env=env, stdout=stdout, check=True, cwd="/")
    return time.perf_counter() - start


def rounds(variants: dict, count: int) -> dict:
    """Median time of each variant over ``count`` rounds, the variants taking turns."""
    times = {name: [] for name in variants}
    for _ in range(count):
        for name, job in variants.items():
            times[name].append(job())
    return {name: statistics.median(values) for name, values in times.items()}


def peak_memory(tree, args) -> float:
    """Max RSS (MB) of ``python -m kinacc ARGS``, read from ``/usr/bin/time -v``."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    out = subprocess.run(["/usr/bin/time", "-v", sys.executable, "-m", "kinacc", *args], env=env,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, cwd="/",
                         check=False)
    for line in out.stderr.splitlines():
        if "Maximum resident set size" in line:
            return int(line.split(":")[1]) / 1024
    raise RuntimeError(out.stderr[-2000:])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=100_000)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--before", type=Path, help="a kinacc source tree to compare with")
    parser.add_argument("--memory", action="store_true",
                        help="also the peak memory of the 1,000,000-sample commands (minutes)")
    args = parser.parse_args()
    N = args.samples
    pairs = 6
    trees = {"after": ROOT}
    if args.before:
        trees["before"] = args.before.resolve()
    variants = {}
    for label, tree in trees.items():
        for fmt in ("csv", "json"):
            command = ["-m", "kinacc", "solve", "fanuc", "--intervals", str(N - 1), "--format",
                       fmt, "--quiet"]
            variants[f"{fmt} {label}"] = lambda tree=tree, command=command: run(tree, command)
    variants["analysis"] = lambda: run(ROOT, ["-c", ANALYSIS, str(N - 1)])
    # solve's default table at 20,000 intervals against the analysis of the same grid
    variants["solve 20000"] = lambda: run(ROOT, ["-m", "kinacc", "solve", "fanuc", "--intervals",
                                                 "20000", "--quiet"])
    variants["analysis 20000"] = lambda: run(ROOT, ["-c", ANALYSIS, "20000"])
    # start-up: a short JSON run against the bare imports
    for label, tree in trees.items():
        variants[f"startup {label}"] = lambda tree=tree: run(tree, [
            "-m", "kinacc", "compare", "fanuc", "--format", "json"])
    variants["imports"] = lambda: run(ROOT, ["-c", "import numpy, yaml, click"])
    print(f"FANUC, {N:,} samples ({N * pairs:,} CSV rows), median of {args.rounds} interleaved "
          "rounds, whole process, stdout to /dev/null")
    medians = rounds(variants, args.rounds)
    for name, seconds in medians.items():
        extra = ""
        if name.startswith("csv"):
            extra = f"  {seconds / (N * pairs) * 1e6:.2f} µs/row"
        elif name.startswith("json") or name == "analysis":
            extra = f"  {seconds / N * 1e6:.2f} µs/sample"
        print(f"  {name:<12} {seconds:7.3f} s{extra}")
    if args.before:
        for fmt in ("csv", "json"):
            ratio = medians[f"{fmt} before"] / medians[f"{fmt} after"]
            print(f"  {fmt}: before / after = {ratio:.2f}")
    print(f"  solve fanuc --intervals 20000 (default table) / its analysis = "
          f"{medians['solve 20000'] / medians['analysis 20000']:.2f}")
    for label in trees:
        print(f"  start-up {label}: compare fanuc --format json / import numpy, yaml, click = "
              f"{medians[f'startup {label}'] / medians['imports']:.2f}")
    if args.memory:
        with tempfile.TemporaryDirectory() as folder:
            figure = os.path.join(folder, "f.png")
            commands = {
                "compare (summary)": ["compare", "fanuc", "--intervals", "1000000", "-q"],
                "check": ["check", "fanuc", "--intervals", "1000000", "-q"],
                "solve --plot": ["solve", "fanuc", "--intervals", "1000000", "--plot", figure,
                                 "-q"],
                "solve (default)": ["solve", "fanuc", "--intervals", "1000000", "-q"],
            }
            print("peak memory (max RSS), FANUC at --intervals 1000000:")
            for name, command in commands.items():
                print(f"  {name:<18} {peak_memory(ROOT, command):7.0f} MB")


if __name__ == "__main__":
    main()
