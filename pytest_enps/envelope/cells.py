"""Judging points of a map: each point's episode, batched through ``drive_many``.

A :class:`Runner` holds one model with its binding, seed and oracle.  :meth:`Runner.run` takes
points (full sets of parameter values), builds each one's scenario (:func:`~.turn.setup_of`:
the test road, its obstacle, its perturbations) and drives them with
:func:`~pytest_enps.sim.drive_many`, one call per set of binding constants (an invalid scenario
is an INVALID cell, never driven), so every episode runs on the compiled loop when it covers
the scenario and the model.  Each point becomes a
:class:`Cell`: its values, verdict, figures and the command that replays it.
"""

from __future__ import annotations

import shlex
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from pytest_enps.envelope.parameters import PARAMETERS, Target
from pytest_enps.envelope.turn import setup_of
from pytest_enps.errors import EnpsInputError
from pytest_enps.scenarios import Scenario
from pytest_enps.search.objectives import run_badness
from pytest_enps.sim import Limits, drive_many
from pytest_enps.sim.bindings import Binding
from pytest_enps.sim.run import Run

__all__ = ["Cell", "Runner", "cell_of_run"]

GRID, PROBE = "grid", "probe"
CRUISE = "cruise"


@dataclass(frozen=True)
class Cell:
    """One judged point: ``kind`` (``grid``, or ``probe`` for a bisection midpoint), every
    parameter's value, the verdict and its description, the run's figures (progress as a
    fraction of the road, clearance and lateral offset in m, OOB as a fraction of the body,
    simulated s, the search's badness) and the command replaying it."""

    kind: str
    values: Mapping[str, float]
    outcome: str
    description: str
    progress: float
    min_clearance: float
    max_oob: float
    max_lateral: float
    sim_time: float
    badness: float
    replay: str

    def to_dict(self) -> dict[str, Any]:
        return {
            "kind": self.kind, "outcome": self.outcome,
            "values": {n: PARAMETERS[n].json_value(v) for n, v in self.values.items()},
            "description": self.description, "progress": self.progress,
            "min_clearance": self.min_clearance, "max_oob": self.max_oob,
            "max_lateral": self.max_lateral, "sim_time": self.sim_time,
            "badness": self.badness, "replay": self.replay,
        }  # fmt: skip


def cell_of_run(kind: str, values: Mapping[str, float], run: Run, replay: str) -> Cell:
    return Cell(
        kind, dict(values), run.outcome, run.description, float(run.progress),
        float(run.min_clearance), float(run.max_oob), float(run.max_lateral),
        float(run.sim_time), float(run_badness(run)), replay,
    )  # fmt: skip


@dataclass
class Runner:
    """One model's episodes.  ``model_arg`` and ``options`` are the model and the options as
    the replay command gives them (``--binding B.toml``, ...); ``shown`` the parameters every
    replay command names even at their default (the map's axes)."""

    model: Any
    model_arg: str
    binding: Binding = field(default_factory=Binding)
    seed: int = 0
    limits: Limits = field(default_factory=Limits)
    options: Sequence[str] = ()
    shown: Sequence[str] = ()

    @property
    def defaults(self) -> dict[str, float]:
        """Each parameter's value where a map does not set it: its registry default, or for a
        binding constant the binding's own value (a ``--weights`` file's cruise speed)."""
        return {
            name: float(self.binding.constants.get(p.key, p.default))
            if p.target is Target.BINDING else p.default
            for name, p in PARAMETERS.items()
        }  # fmt: skip

    def limits_for(self, values: Mapping[str, float]) -> Limits:
        """The oracle for these values: a cruise speed below the binding's stretches the time
        limit by as much (the limit is 3x the time at the binding's cruise speed), so a slow
        robot is judged on the lane, not on a clock set for a faster one."""
        base = self.defaults[CRUISE]
        stretch = max(1.0, base / values[CRUISE]) if values[CRUISE] > 0 < base else 1.0
        if stretch == 1.0:
            return self.limits
        return replace(self.limits, seconds_per_metre=self.limits.seconds_per_metre * stretch,
                       min_time_limit=self.limits.min_time_limit * stretch)  # fmt: skip

    def replay_command(self, values: Mapping[str, float]) -> str:
        """The ``enps envelope --cell`` command that drives this point again."""
        defaults = self.defaults
        words = [f"{name}={p.text(values[name])}" for name, p in PARAMETERS.items()
                 if name in self.shown or values[name] != defaults[name]]  # fmt: skip
        argv = ["enps", "envelope", self.model_arg, "--cell", *words, "--seed", str(self.seed)]
        if self.limits.oob_tolerance:
            argv += ["--oob-tolerance", repr(self.limits.oob_tolerance)]
        return shlex.join([*argv, *self.options])

    def check(self) -> None:
        """Refuse, before any episode, a binding the model cannot take with the parameters'
        constants (a model without ``cruiseSpeed``, say)."""
        constants = setup_of({}).constants
        bound = replace(self.binding, constants={**self.binding.constants, **constants})
        bound.check(self.model.variable_names, self.model.enzyme_names, str(self.model.path))

    def check_points(self, points: Sequence[Mapping[str, float]], what: str) -> None:
        """Refuse, before any episode, points whose scenario cannot be built: one line, after
        ``what`` (the option that gave them)."""
        for point in points:
            try:
                setup_of({**self.defaults, **point})
            except EnpsInputError as error:
                raise EnpsInputError(f"{what}: {error.one_line}") from None

    def run(self, points: Sequence[Mapping[str, float]], kind: str = GRID) -> list[Cell]:
        """A cell per point (values of the parameters not given: their defaults)."""
        defaults = self.defaults
        full = [{**defaults, **{name: float(v) for name, v in p.items()}} for p in points]
        runs: list[Run | None] = [None] * len(full)
        # one drive_many per binding and oracle: the constants and time limit differ by cell
        groups: dict[tuple[Any, ...], list[tuple[int, Scenario]]] = {}
        for index, values in enumerate(full):
            setup = setup_of(values)
            key = (tuple(sorted(setup.constants.items())), self.limits_for(values))
            groups.setdefault(key, []).append((index, setup.scenario))
        for (constants, limits), members in groups.items():
            binding = replace(self.binding, constants={**self.binding.constants, **dict(constants)})
            done = drive_many([w for _, w in members], self.model, binding=binding,
                              seeds=self.seed, limits=limits)  # fmt: skip
            for (index, _), run in zip(members, done, strict=True):
                runs[index] = run
        return [
            cell_of_run(kind, values, run, self.replay_command(values))
            for values, run in zip(full, runs, strict=True)
            if run is not None
        ]
