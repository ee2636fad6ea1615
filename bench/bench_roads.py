"""Road building speed: a 200-point AmbieGen road with its polygon and validity check.

Goal (issue 3): ≤ 2 ms per road.  Prints the median of several runs for each stage and, for
comparison, the same road in the ``sbst`` preset, the features, and ``locate`` per robot step.

    python bench/bench_roads.py
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

import numpy as np

from pytest_enps.roads import EPUCK, SBST, AmbieGenGenome, Road, road_features, validate
from pytest_enps.roads.locate import locate_on_polyline
from pytest_enps.roads.spline import FloatArray

RUNS = 7
#: A genome from ``enps road generate --seed 3`` whose E-puck road has about 200 points.
GENOME = AmbieGenGenome.from_lists(
    [
        [0, 12, 0],
        [0, 17, 0],
        [2, 0, 48],
        [1, 0, 21],
        [0, 10, 0],
        [0, 16, 0],
        [2, 0, 17],
        [2, 0, 71],
        [2, 0, 49],
        [0, 8, 0],
        [0, 5, 0],
        [0, 13, 0],
        [0, 13, 0],
        [0, 10, 0],
        [1, 0, 63],
    ]
)


def median_ms(work: Callable[[], object], repeat: int) -> float:
    """Median over ``RUNS`` runs of the mean time of ``repeat`` calls, in milliseconds."""
    samples = []
    for _ in range(RUNS):
        start = time.perf_counter()
        for _ in range(repeat):
            work()
        samples.append((time.perf_counter() - start) / repeat * 1e3)
    return statistics.median(samples)


def main() -> None:
    points = np.array(GENOME.decode(EPUCK).points)
    sparse = np.array(GENOME.decode(SBST).points)
    road = Road.from_points(points)
    assert validate(road).valid, validate(road)
    spine_count = len(road.spine_points)
    print(f"epuck road: {len(points)} points, {spine_count} spine points, {road.length:.3f} m")

    def build_epuck() -> object:
        fresh = Road.from_points(points)
        return fresh.polygon, validate(fresh)

    def build_sbst() -> object:
        fresh = Road.from_points(sparse, SBST)
        return fresh.polygon, validate(fresh)

    def features() -> object:
        return road_features(Road.from_points(points))

    def brute(xy: FloatArray) -> object:
        return locate_on_polyline(road.spine_points, xy)

    one = np.array([road.spine_points[300] + [0.01, 0.02]])
    road.locate(one)  # build the k-d tree outside the timings
    trajectory = road.spine_points[::2] + 0.01
    rows = [
        ("epuck: from_points + polygon + validate (goal <= 2 ms)", median_ms(build_epuck, 200)),
        ("sbst:  from_points + polygon + validate (sparse points)", median_ms(build_sbst, 200)),
        ("epuck: from_points + features", median_ms(features, 100)),
        ("locate 1 point: k-d tree (road's)", median_ms(lambda: road.locate(one), 2000)),
        ("locate 1 point: brute force", median_ms(lambda: brute(one), 2000)),
        (
            f"locate {len(trajectory)} points: k-d tree",
            median_ms(lambda: road.locate(trajectory), 50),
        ),
        (f"locate {len(trajectory)} points: brute force", median_ms(lambda: brute(trajectory), 20)),
        ("genome decode (epuck, densified)", median_ms(lambda: GENOME.decode(EPUCK), 200)),
    ]
    for label, value in rows:
        print(f"{label:<58} median {value:8.3f} ms  ({RUNS} runs)")


if __name__ == "__main__":
    main()
