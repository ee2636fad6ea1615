"""The world's cell grid: the compiled counting sort gives the tables sorting gives."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pytest_enps.sim import World
from pytest_enps.sim._geometry import Grid, _sorted_table
from pytest_enps.sim._kernel import grid_cells


def _pieces(world: World, radius: float, h: float):  # type: ignore[no-untyped-def]
    """Grid.build's inputs to both table builders, for one radius and cell size."""
    segs = world.segments
    n = len(segs)
    grid = Grid.build(segs, np.full(n, radius), h)
    pieces = np.maximum(np.ceil(np.sqrt(segs.ee[:n]) / h).astype(np.intp), 1)
    owner = np.repeat(np.arange(n), pieces)
    k = np.arange(len(owner)) - np.repeat(np.cumsum(pieces) - pieces, pieces)
    t0, t1 = k / pieces[owner], (k + 1) / pieces[owner]
    pex, pey = (t1 - t0) * segs.ex[owner], (t1 - t0) * segs.ey[owner]
    pax, pay = segs.ax[owner] + t0 * segs.ex[owner], segs.ay[owner] + t0 * segs.ey[owner]
    reach = np.full(len(owner), radius) + h * math.sqrt(0.5)
    span = math.ceil(radius / h + math.sqrt(0.5)) + 1
    shape = (pax, pay, pex, pey, np.maximum(pex * pex + pey * pey, 1e-300), reach,
             owner.astype(np.int64), grid.x0, grid.y0, h)  # fmt: skip
    return grid, shape, n, span


@pytest.mark.parametrize(("radius", "h"), [(0.12, 0.01), (0.03, 0.02)])
def test_the_counting_sort_gives_the_sorted_pairs_tables(bend: World, radius: float,
                                                         h: float) -> None:  # fmt: skip
    grid, shape, n, span = _pieces(bend, radius, h)
    fast = grid_cells(*shape, grid.nx, grid.ny, span, n)
    sorted_ = _sorted_table(*shape, grid.ny, n, span, n)
    assert len(fast[0]) > 10
    for got, want in zip(fast, sorted_, strict=True):
        assert got.shape == want.shape
        assert np.array_equal(got, want)
    assert np.array_equal(grid.keys, fast[0])
    assert np.array_equal(grid.flat, fast[3])


def test_a_window_off_the_grid_falls_back_to_sorting(bend: World) -> None:
    grid, shape, n, span = _pieces(bend, 0.05, 0.02)
    assert len(grid_cells(*shape, grid.nx, 3, span, n)[0]) == 0  # 3 rows: cells off the grid
