"""The output files: Weights.txt in the authors' format, front CSV, the JSON checkpoint."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pytest_enps.errors import EnpsInputError
from pytest_enps.sim.bindings import AUTHORS_SENSORS, AUTHORS_WEIGHTS, read_weights
from pytest_enps.tune.outputs import (
    check_out,
    load_checkpoint,
    number_text,
    save_checkpoint,
    weights_text,
)

INPUTS = [variable for variable, _ in AUTHORS_SENSORS]


def test_the_authors_weights_come_out_as_the_authors_wrote_them(shared_dir: Path) -> None:
    theirs = (shared_dir / "reference" / "authors" / "Weights.txt").read_text(encoding="utf-8")
    assert weights_text(INPUTS, AUTHORS_WEIGHTS).strip() == theirs.strip()


def test_tuned_values_read_back_to_the_same_floats(tmp_path: Path) -> None:
    values = {**AUTHORS_WEIGHTS, "weightLeft1": 11.894766173478386, "cruiseSpeed": 1 / 3}
    path = tmp_path / "W.txt"
    path.write_text(weights_text(INPUTS, values), encoding="utf-8")
    assert read_weights(path) == values
    assert number_text(6.0) == "6"
    assert number_text(-2.5) == "-2.5"


def test_checkpoint_is_json_and_a_damaged_one_is_one_line(tmp_path: Path) -> None:
    save_checkpoint(tmp_path, {"kind": "enps-tune", "x": [1.5]})
    assert json.loads((tmp_path / "checkpoint.json").read_text()) == {"kind": "enps-tune",
                                                                      "x": [1.5]}  # fmt: skip
    assert load_checkpoint(tmp_path) == {"kind": "enps-tune", "x": [1.5]}
    for text, message in [('{"kind": "enps-tune", "x": NaN}', "NaN is not a number"),
                          ('{"kind": "enps-tu', "not a readable checkpoint"),
                          ('{"kind": "enps-search"}', "not an enps tune checkpoint")]:  # fmt: skip
        (tmp_path / "checkpoint.json").write_text(text)
        with pytest.raises(EnpsInputError, match=message) as raised:
            load_checkpoint(tmp_path)
        assert "\n" not in str(raised.value)


def test_a_folder_of_another_run_is_refused_unless_resumed(tmp_path: Path) -> None:
    check_out(tmp_path, resume=False)
    (tmp_path / "front.json").write_text("[]")
    with pytest.raises(EnpsInputError, match="holds another tuning run"):
        check_out(tmp_path, resume=False)
    with pytest.raises(EnpsInputError, match=r"no checkpoint\.json to resume from"):
        check_out(tmp_path, resume=True)
    (tmp_path / "f").write_text("")
    with pytest.raises(EnpsInputError, match="not a folder"):
        check_out(tmp_path / "f", resume=False)
