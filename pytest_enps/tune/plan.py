"""Everything a tuning run needs, read and checked before any work: the model, its binding
and starting constants, the parameters, the training and held-out suites, the output folder.
Any bad input is one line here, before the first episode."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pytest_enps.errors import EnpsFileNotFoundError, EnpsInputError
from pytest_enps.sim.bindings import Binding, binding_for
from pytest_enps.tune.config import TuneConfig
from pytest_enps.tune.evaluate import Model
from pytest_enps.tune.params import Parameter, check_parameters, default_parameters, encode
from pytest_enps.tune.suite import HELD_OUT_STREAM, SuiteRoad, campaign_suite, random_suite

__all__ = ["Plan", "make_plan"]


@dataclass(frozen=True)
class Plan:
    model_path: Path
    model: Model
    binding: Binding
    binding_path: Path | None  # the TOML the binding came from (for the adversarial search)
    weights_path: Path | None  # the starting Weights.txt, if one was given
    parameters: tuple[Parameter, ...]
    train: tuple[SuiteRoad, ...]
    held_out: tuple[SuiteRoad, ...]
    variables: tuple[str, ...]

    @property
    def start(self) -> list[float]:
        """The starting constants in the unit cube, pulled inside it where they lie outside
        a range the user narrowed."""
        return [min(max(u, 0.0), 1.0) for u in encode(self.parameters, self.binding.constants)]

    @property
    def names(self) -> list[str]:
        return [p.name for p in self.parameters]

    def replay(
        self, road: Path, seed: int, weights: Path | None, oob_tolerance: float = 0.0
    ) -> str:
        """The ``enps drive`` command that drives ``road`` as the run did, with ``weights``
        (the tuned ``Weights.txt``; ``None``: the constants the run started from)."""
        import shlex

        chosen = weights or self.weights_path
        return shlex.join([
            "enps", "drive", str(self.model_path), "--road", str(road), "--seed", str(seed),
            *(["--binding", str(self.binding_path)] if self.binding_path else []),
            *(["--weights", str(chosen)] if chosen else []),
            *(["--oob-tolerance", f"{oob_tolerance:g}"] if oob_tolerance else []),
        ])  # fmt: skip


def make_plan(
    model: str | Path,
    config: TuneConfig,
    *,
    parameters: Sequence[Parameter] | None = None,
    binding: str | Path | None = None,
    weights: str | Path | None = None,
    corpus: Sequence[SuiteRoad] = (),
    campaigns: Sequence[str | Path] = (),
) -> Plan:
    from pytest_enps.psystem import load

    model_path = Path(model)
    if not model_path.is_file():
        raise EnpsFileNotFoundError(str(model_path))
    loaded: Any = load(model_path)
    if weights is not None and not Path(weights).is_file():
        raise EnpsFileNotFoundError(str(weights))
    chosen = binding_for(model_path, binding, weights)
    toml = Path(binding) if binding else model_path.with_suffix(".toml")
    if parameters:  # a named parameter the model lacks is named as one
        check_parameters(parameters, chosen.constants, loaded.variable_names, str(model_path))
    # any (other) constant the binding or a weights file sets that the model lacks: one line
    # now, not an error in every worker later
    chosen.check(loaded.variable_names, loaded.enzyme_names, str(model_path))
    params = tuple(parameters) if parameters else tuple(default_parameters(chosen.constants))
    train = list(corpus)
    for folder in campaigns:
        train += campaign_suite(Path(folder), config.campaign_limit)
    train += random_suite(config.train_random, config.seed)
    if not train:
        raise EnpsInputError(
            "the training suite is empty: give random roads (--train-random N), a corpus with "
            "this model's failures or an enps search campaign (--campaign DIR)"
        )
    held_out = random_suite(config.held_out, config.seed, HELD_OUT_STREAM)
    return Plan(
        model_path=model_path,
        model=Model.of(model_path),
        binding=chosen,
        binding_path=toml if binding or toml.is_file() else None,
        weights_path=Path(weights) if weights is not None else None,
        parameters=params,
        train=tuple(_unique(train)),
        held_out=tuple(held_out),
        variables=tuple(loaded.variable_names),
    )


def _unique(suite: Sequence[SuiteRoad]) -> list[SuiteRoad]:
    """The suite without repeats (the same road at the same seed counts once)."""
    seen: set[str] = set()
    kept = []
    for entry in suite:
        if entry.key not in seen:
            seen.add(entry.key)
            kept.append(entry)
    return kept
