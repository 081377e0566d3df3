"""Benchmark (not a test): a 1,000-variant sweep of the planar four-bar, 1 worker against N.

    python benchmarks/bench_sweep.py [--variants 1000] [--intervals 24] [--workers 2] [--rounds 3]

Times ``kinacc.derive.sweep.run`` — what ``kinacc sweep planar-four-bar --vary crank=…
--workers N`` runs, without the process start and the output — on ``--variants`` crank lengths
from 30 to 50 mm, with ``--workers 1`` (serially, in this process) and with ``--workers N``
(local processes; the pool's start-up is counted), in rounds that alternate the two (this
machine is shared and its speed changes within minutes: each ratio compares neighbours in
time). Prints each round and the median ratio; checks that both runs give the same rows.
"""

from __future__ import annotations

import argparse
import pathlib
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
    ratios = []
    for index in range(args.rounds):
        start = time.perf_counter()
        serial = run(study, grid, workers=1)
        one = time.perf_counter() - start
        start = time.perf_counter()
        parallel = run(study, grid, workers=args.workers)
        many = time.perf_counter() - start
        assert parallel == serial, "the parallel rows differ from the serial ones"
        ratios.append(one / many)
        print(f"round {index + 1}: 1 worker {one:7.2f} s ({1e3 * one / n:.1f} ms/variant), "
              f"{args.workers} workers {many:7.2f} s: {one / many:.2f}×")
    print(f"median speed-up with {args.workers} workers: {statistics.median(ratios):.2f}×")


if __name__ == "__main__":
    main()
