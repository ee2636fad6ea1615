"""The world's cell grid: the compiled counting sort gives the tables sorting gives."""

from __future__ import annotations

import numpy as np
import pytest

from pytest_enps.sim import World
from pytest_enps.sim._geometry import Grid, _sorted_table, grid_pairs_of
from pytest_enps.sim._kernel import grid_cells


@pytest.mark.parametrize(("radius", "h"), [(0.12, 0.01), (0.03, 0.02)])
def test_the_counting_sort_gives_the_sorted_pairs_tables(
    bend: World, radius: float, h: float
) -> None:
    segs = bend.segments
    n = len(segs)
    _, _, nx, ny, pairs = grid_pairs_of(segs, np.full(n, radius), h)
    fast = grid_cells(pairs, n, nx * ny, segs.dummy)
    sorted_ = _sorted_table(pairs, n, segs.dummy)
    assert len(np.unique(pairs)) < len(pairs)  # repeats to drop (a cell near two pieces)
    assert len(fast[0]) > 10
    for got, want in zip(fast, sorted_, strict=True):
        assert got.dtype == want.dtype
        assert got.shape == want.shape
        assert np.array_equal(got, want)
    grid = Grid.build(segs, np.full(n, radius), h)
    assert np.array_equal(grid.keys, fast[0])
    assert np.array_equal(grid.flat, fast[3])


def test_a_pair_off_the_grid_falls_back_to_sorting(bend: World) -> None:
    segs = bend.segments
    n = len(segs)
    *_, pairs = grid_pairs_of(segs, np.full(n, 0.05), 0.02)
    last = int(pairs.max() // (n + 1))
    assert len(grid_cells(pairs, n, last + 1, segs.dummy)[0]) > 0
    assert len(grid_cells(pairs, n, last, segs.dummy)[0]) == 0  # the last cell is off it
