"""The closed-loop evaluator's depth probe: it measures how far a failing run goes off the road
without changing the verdict, and no other episode of the batch changes what it measures."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from pytest_enps.errors import EnpsInputError
from pytest_enps.search import SimEvaluator
from pytest_enps.search.evaluation import episode_badness
from pytest_enps.sim import Limits
from pytest_enps.sim.batch import drive_many
from pytest_enps.sim.shapes import curved_roads

from .conftest import MODELS


def test_the_depth_probe_keeps_the_verdict_and_measures_past_it() -> None:
    road, other = curved_roads(2)
    probing = SimEvaluator.for_model(MODELS / "m1.pep")
    plain = replace(probing, depth_horizon=0.0)
    (deep,) = probing.run([road], [0])
    (verdict,) = plain.run([road], [0])
    assert verdict.outcome == "FAIL"
    assert verdict.description.startswith("drove off the road")
    assert replace(deep, depth=verdict.depth) == verdict  # everything but the depth is the same
    assert verdict.depth == verdict.max_oob
    assert deep.depth > 10 * deep.max_oob
    assert episode_badness(deep) > episode_badness(verdict) >= 1
    # the other episode of a batch (and its own verdict time) does not move the measurement
    assert probing.run([other, road], [5, 0])[1] == deep


def test_a_longer_tolerance_replays_the_same_trajectory_up_to_the_verdict() -> None:
    (road,) = curved_roads(1)
    model = MODELS / "m1.pep"
    (strict,) = drive_many([road], model, seeds=[0])
    (loose,) = drive_many([road], model, seeds=[0], limits=Limits(oob_tolerance=0.999))
    assert loose.steps > strict.steps
    assert np.array_equal(loose.poses[: strict.steps + 1], strict.poses)


def test_a_model_changed_during_a_campaign_is_a_one_line_error(tmp_path: Path) -> None:
    model = tmp_path / "m1.pep"
    model.write_bytes((MODELS / "m1.pep").read_bytes())
    evaluator = SimEvaluator.for_model(model)
    model.write_bytes(model.read_bytes() + b"\n")  # before a worker first loads it
    with pytest.raises(EnpsInputError, match=r"m1\.pep: changed since the campaign started$"):
        evaluator.run(curved_roads(1), [0])
