"""The batched NumPy engine equals the single engine, instance by instance (generated models).

Only exactly rounded functions are generated (abs, sqrt, floor, sign, min, max) so that the
comparison can be exact: NumPy's transcendental functions may differ from the C library's in
the last bit.  Models draw no random choices (the batch's random stream is its own).
"""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pytest_enps.errors import EnpsRuntimeError
from pytest_enps.psystem import loads
from pytest_enps.psystem.engine import Engine
from tests.psystem.test_semantics import random_models

batch = pytest.importorskip("pytest_enps.psystem.batch")

EXACT_FUNCTIONS = ["abs", "sqrt", "floor", "sign"]
EXACT_PAIRS = ["min", "max"]
INSTANCE_VALUES = [0.5, -1.5, 2.0, 7.0]


@given(
    source=random_models(random_choice=False, functions=EXACT_FUNCTIONS, pairs=EXACT_PAIRS),
    steps=st.integers(1, 6),
)
def test_batch_equals_single_engines(source: str, steps: int) -> None:
    model = loads(source, file="gen.pep")
    first = model.names[0]
    singles = []
    for value in INSTANCE_VALUES:
        engine = Engine(model)
        engine.set(first, value)
        singles.append(engine)
    batched = batch.BatchEngine(model, len(INSTANCE_VALUES))
    batched.set(first, INSTANCE_VALUES)
    for step in range(1, steps + 1):
        failed = False
        for engine in singles:
            try:
                engine.step()
            except EnpsRuntimeError:
                failed = True
        if failed:
            with pytest.raises(EnpsRuntimeError, match=f"at step {step}"):
                batched.step()
            return
        batched.step()
        for instance, engine in enumerate(singles):
            for name in model.names:
                expected = float(engine.get(name))
                actual = float(batched.get(name)[instance])
                assert expected == actual, (
                    f"step {step} instance {instance} `{name}`: single {expected!r}, "
                    f"batch {actual!r}"
                )
