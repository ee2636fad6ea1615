"""The compiled episode loop: the single path's floats, steps and verdicts, and its limits."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pytest_enps.psystem import load, loads
from pytest_enps.psystem._flat import enps_step, flatten
from pytest_enps.psystem.engine import Engine
from pytest_enps.sim import Binding, Limits, World, _compiled, drive
from pytest_enps.sim.batch import drive_many
from pytest_enps.sim.episode import NOISE_BLOCK
from pytest_enps.sim.shapes import curved_roads, straight_spine, world_from_spine
from tests.sim.conftest import same_run

REFERENCE = Path(__file__).parents[3] / "shared" / "reference" / "pep"

# Every operation the tables cover, enzymes that switch programs on and off, a division by
# zero (inf), 0/0 (nan) and sign/floor/sqrt of negative values.
COVERED = """
ops = {
    H = {a, b, c};
    structure = [a [b ]b [c ]c ]a;
    a = {
        var = {x, y, z, q};
        E = {e};
        pr = {min((x) (y)) + max((y) (z)) * abs(~q) - floor(x / 3) [e -> ] 1|x + 2|y};
        pr = {sign(q - 2) + sqrt(x) + (x >= y) + (y <= z) + (z != q) [e -> ] 1|z};
        var0 = (1, 2.5, -3, 4);
        E0 = (2);
    };
    b = {
        var = {u, w};
        pr = {u / w + 1 -> 1|u};
        var0 = (1, 0);
    };
    c = {
        var = {r};
        pr = {(x == y) + (x < q) * (y > z) - 0.5 * q + r -> 1|q + 1|e + 1|r};
        var0 = (0);
    };
}
"""


def _flat_steps(model, steps):  # type: ignore[no-untyped-def]
    flat = flatten(model)
    assert flat is not None
    v = np.array(Engine(model, on_error="nan").raw, dtype=np.float64)
    work = (np.zeros(max(flat.programs, 1)), np.zeros(max(flat.programs, 1), dtype=np.bool_),
            np.zeros(flat.stack + 1))  # fmt: skip
    for _ in range(steps):
        enps_step(v, flat.ints, flat.layout, flat.consts, flat.shares, *work)
        yield v.copy()


def _same_as_engine(model, steps: int = 40) -> None:  # type: ignore[no-untyped-def]
    engine = Engine(model, on_error="nan")
    for k, values in enumerate(_flat_steps(model, steps), start=1):
        engine.step()
        expected = np.array(engine.raw, dtype=np.float64)
        assert np.array_equal(values, expected, equal_nan=True), (model.name, k)


def test_the_tables_step_as_the_engine_does() -> None:
    model = loads(COVERED)
    _same_as_engine(model)
    final = list(_flat_steps(model, 40))[-1]
    assert not np.isfinite(final[model.names.index("u")])  # 1/0 reached the state


@pytest.mark.parametrize("name", ["m1.pep", "m2.pep"])
def test_the_paper_models_are_covered(name: str) -> None:
    _same_as_engine(load(Path(__file__).parents[2] / "models" / name), 60)


def test_the_reference_models_the_tables_cover_step_as_the_engine_does() -> None:
    paths = sorted(REFERENCE.glob("**/*.pep"))
    if not paths:
        pytest.skip("../shared/reference/pep is not here")
    covered = 0
    for path in paths:
        try:
            model = load(path)
        except Exception:  # the malformed ones are the parser's tests
            continue
        if flatten(model) is not None:
            _same_as_engine(model, 30)
            covered += 1
    assert covered >= 10


@pytest.mark.parametrize(
    "production",
    ["sin(x) -> 1|x", "x ^ 2 -> 1|x", "log(x + 1) -> 1|x"],
)
def test_what_the_tables_do_not_cover_runs_on_the_numpy_engines(production: str) -> None:
    model = loads(f"m = {{ H = {{a}}; structure = [a ]a; a = {{ var = {{x}};"
                  f" pr = {{{production}}}; var0 = (1); }}; }}")  # fmt: skip
    assert flatten(model) is None


def test_a_random_choice_of_programs_is_not_covered() -> None:
    model = loads(
        "m = { H = {a}; structure = [a ]a; a = { var = {x};"
        " pr = {x + 1 -> 1|x}; pr = {x + 2 -> 1|x}; var0 = (1); }; }"
    )
    assert flatten(model) is None


_same = same_run


def test_long_episodes_draw_noise_as_the_single_path(
    m2: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Past its rows of noise (2,048 steps; one block of 256 here, so that the single path
    to compare with runs a short road) the loop asks Python for the next rows."""
    monkeypatch.setattr(_compiled, "NOISE_CHUNK", NOISE_BLOCK)
    world = world_from_spine(straight_spine(0.6))
    (run,) = drive_many([world], load(m2), seeds=[9])
    assert run.steps > 2 * NOISE_BLOCK  # two fresh draws at least
    _same(run, drive(world, m2, seed=9, compiled=False))


def test_off_road_steps_resume_with_the_oob_fraction(m1: Path, bend: World) -> None:
    """With half the body allowed off, every step touching a border goes back to shapely."""
    limits = Limits(oob_tolerance=0.5, record_variables=True)
    (run,) = drive_many([bend], load(m1), seeds=[4], limits=limits)
    single = drive(bend, m1, seed=4, limits=limits, compiled=False)
    _same(run, single)
    assert np.count_nonzero(run.oob) > 10  # many resumes
    assert run.variables is not None
    assert single.variables is not None
    for name, values in single.variables.items():
        assert np.array_equal(values, run.variables[name]), name


def test_stuck_and_timeout_verdicts(tmp_path: Path, straight: World) -> None:
    still = tmp_path / "still.pep"
    still.write_text(
        "still = { H = {a}; structure = [a ]a; a = { var = {s1, lw, rw};"
        " pr = {0 * s1 + 0 * lw + 0 * rw -> 1|lw + 1|rw}; var0 = (0, 0, 0); }; }"
    )
    binding = Binding(sensors=(("s1", "ps7"),), constants={})
    stuck = drive_many([straight], still, binding=binding, seeds=[1])[0]
    assert stuck.description.startswith("stuck at ")
    _same(stuck, drive(straight, still, binding=binding, seed=1, compiled=False))
    limits = Limits(stuck_time=1e6, min_time_limit=5.0, seconds_per_metre=1.0)
    late = drive_many([straight], still, binding=binding, seeds=[1], limits=limits)[0]
    assert late.description.endswith(" after 5.024 s")
    _same(late, drive(straight, still, binding=binding, seed=1, limits=limits, compiled=False))


@pytest.mark.parametrize("conversion", ["raw", "proximity"])
def test_other_conversions(conversion: str, tmp_path: Path, bend: World) -> None:
    model = tmp_path / "gain.pep"  # one program per membrane: no random choice
    model.write_text(
        "gain = { H = {a, b}; structure = [a [b ]b ]a;"
        " a = { var = {s1, lw}; pr = {0.5 + s1 * 0.0001 + 0 * lw -> 1|lw}; var0 = (0, 0); };"
        " b = { var = {s2, rw}; pr = {0.5 + s2 * 0.0001 + 0 * rw -> 1|rw}; var0 = (0, 0); }; }"
    )
    binding = Binding(sensors=(("s1", "ps7"), ("s2", "ps0")), conversion=conversion,
                      constants={})  # fmt: skip
    assert _compiled.plan(load(model)) is not None
    runs = drive_many([bend], model, binding=binding, seeds=[2], limits=Limits(noise=False))
    _same(
        runs[0],
        drive(bend, model, binding=binding, seed=2, limits=Limits(noise=False), compiled=False),
    )


def test_the_compiled_loop_can_be_switched_off(monkeypatch: pytest.MonkeyPatch) -> None:
    assert _compiled.available()
    monkeypatch.setenv("ENPS_COMPILED", "0")
    assert not _compiled.available()
    assert _compiled.plan(load(Path(__file__).parents[2] / "models" / "m2.pep")) is None


def test_the_same_seed_gives_the_same_run_on_either_batch_path(
    m2: Path, bend: World, straight: World
) -> None:
    worlds = [bend, straight, *curved_roads(2, seed=3)]
    a = drive_many(worlds, m2, seeds=[5, 6, 7, 8])
    b = drive_many(worlds, m2, seeds=[5, 6, 7, 8], compiled=False)
    for x, y in zip(a, b, strict=True):
        _same(x, y)
