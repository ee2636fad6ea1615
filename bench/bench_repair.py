"""The greedy repair (``roads.repair.greedy_valid_road``) against its first, quadratic version
(``tests/roads/greedy_reference.py``), on the same seeded AmbieGen genomes a campaign draws.

    python bench/bench_repair.py                  # 40 genomes a preset, 3 rounds
    python bench/bench_repair.py --genomes 100 --rounds 5

Each round times the reference and the fast version back to back (CPU time of this process,
roads and verdicts built afresh) and checks that they give the same roads; the ratio printed is
the median over the rounds of the ratio within a round, so the load of the moment moves both
sides.
"""

from __future__ import annotations

import argparse
import gc
import statistics
import sys
import time
from collections.abc import Callable

import numpy as np
from _util import ROOT

sys.path.insert(0, str(ROOT))  # the reference lives beside the tests that pin it

from pytest_enps.roads import EPUCK, SBST
from pytest_enps.roads.ambiegen import AmbieGenGenome
from pytest_enps.roads.generate import random_ambiegen_genome
from pytest_enps.roads.preset import Preset
from pytest_enps.roads.repair import greedy_valid_road
from pytest_enps.roads.road import Road
from tests.roads.greedy_reference import reference_greedy_valid_road

Repair = Callable[[AmbieGenGenome, Preset], Road]


def timed(repair: Repair, genomes: list[AmbieGenGenome], preset: Preset) -> tuple[float, list]:
    gc.collect()  # drop the previous round's roads, and with them their cached verdicts
    start = time.process_time()
    roads = [repair(genome, preset) for genome in genomes]
    return time.process_time() - start, [(road.points, road.genome) for road in roads]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--genomes", type=int, default=40, help="genomes a preset (default 40)")
    parser.add_argument("--rounds", type=int, default=3, help="rounds (default 3)")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    genomes = [random_ambiegen_genome(rng) for _ in range(args.genomes)]
    for preset in (EPUCK, SBST):
        greedy_valid_road(genomes[0], preset)  # imports (scipy) outside the timings
        ratios, old_times, new_times = [], [], []
        for _ in range(args.rounds):
            old, old_roads = timed(reference_greedy_valid_road, genomes, preset)
            new, new_roads = timed(greedy_valid_road, genomes, preset)
            if old_roads != new_roads:
                sys.exit(f"{preset.name}: the fast repair gave other roads than the reference")
            ratios.append(old / new)
            old_times.append(old / len(genomes) * 1e3)
            new_times.append(new / len(genomes) * 1e3)
        print(
            f"{preset.name}: reference {statistics.median(old_times):.1f} ms, "
            f"fast {statistics.median(new_times):.1f} ms CPU a genome; "
            f"speed-up {statistics.median(ratios):.2f}x "
            f"(rounds {', '.join(f'{r:.2f}' for r in ratios)}; {len(genomes)} genomes, same roads)"
        )


if __name__ == "__main__":
    main()
