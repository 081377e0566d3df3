"""Benchmark (not a test): a 1,000-variant sweep of the planar four-bar, 1 worker against N.

    python benchmarks/bench_sweep.py [--variants 1000] [--intervals 24] [--workers 2] [--rounds 3]

Times ``kinacc.derive.sweep.run`` — what ``kinacc sweep planar-four-bar --vary crank=…
--workers N`` runs, without the process start and the output — on ``--variants`` crank lengths
from 30 to 50 mm, with ``--workers 1`` (serially, in this process) and with ``--workers N``
(local processes; the pool's start-up is counted), in rounds that alternate the two (this
machine is shared and its speed changes within minutes: each ratio compares neighbours in
time). Prints each round and the median ratio; checks that both runs give the same rows.

On a machine that others load, the wall-clock ratio measures them as much as the sweep; so each
round also gives the CPU time the sweep took (this process's for the serial run, its worker
processes' for the parallel one, from ``resource.getrusage``) and the load average: a parallel
CPU time close to the serial one means the workers add little, and that N free cores give
close to N× (the ratio is then serial CPU / (parallel CPU / N), the "CPU bound" of the round).
"""

from __future__ import annotations

import argparse
import os
import pathlib
import resource
import statistics
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from kinacc.derive.sweep import Study, run  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", type=int, default=1000)
    parser.add_argument("--intervals", type=int, default=24)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    path = ROOT / "linkages" / "planar-four-bar.yaml"
    study = Study(file=str(path), text=path.read_text(encoding="utf-8"), intervals=args.intervals)
    n = args.variants
    grid = [{"crank": 30.0 + 20.0 * k / max(n - 1, 1)} for k in range(n)]
    print(f"{n} variants of the planar four-bar, {args.intervals} intervals each; "
          f"{args.workers} workers against 1, {args.rounds} alternating rounds")
    ratios, bounds = [], []
    for index in range(args.rounds):
        load = os.getloadavg()[0]
        cpu = time.process_time()
        start = time.perf_counter()
        serial = run(study, grid, workers=1)
        one = time.perf_counter() - start
        one_cpu = time.process_time() - cpu
        children = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        parallel = run(study, grid, workers=args.workers)
        many = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        many_cpu = (after.ru_utime + after.ru_stime) - (children.ru_utime + children.ru_stime)
        assert parallel == serial, "the parallel rows differ from the serial ones"
        ratios.append(one / many)
        bounds.append(one_cpu / (many_cpu / args.workers))
        print(f"round {index + 1} (load average {load:.1f}): 1 worker {one:7.2f} s "
              f"({1e3 * one / n:.1f} ms/variant, CPU {one_cpu:.2f} s), {args.workers} workers "
              f"{many:7.2f} s (CPU {many_cpu:.2f} s): {one / many:.2f}×, CPU bound "
              f"{bounds[-1]:.2f}×")
    print(f"median speed-up with {args.workers} workers: {statistics.median(ratios):.2f}× "
          f"(CPU bound {statistics.median(bounds):.2f}×)")


if __name__ == "__main__":
    main()
