#!/usr/bin/env python3
"""The speed benchmark, the same as `nsimp-drake bench`: ticks, realtime factors, scaling.

In one process: the realtime factor of the scenario (default: the seed benchmark) for our
controller and the joint inverse-dynamics baseline; every kind of control tick (our law,
its LeafSystem, Drake's InverseDynamicsController, the floor of bare Drake calls) on the
states of one run, as medians, p90 and p99 [µs]; the law's tick on synthetic chains of 7
to 20 joints. Writes benchmark.json, benchmark.md and benchmark.png. A benchmark to run
by hand, not a test.

Usage:
  python scripts/benchmark.py --out runs/bench
  python scripts/benchmark.py --out runs/bench --quick --clock cpu
  python scripts/benchmark.py diagrams/seed_benchmark.yaml --out runs/bench3 --set "controller: {task_dimension: 3}"
"""

import sys

from nsimp_drake import main

if __name__ == "__main__":
    sys.exit(main(["bench", *sys.argv[1:]]))
