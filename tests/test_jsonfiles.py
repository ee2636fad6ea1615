"""The package's one JSON reader: every limit at its boundary, every refusal located."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

from pytest_enps.errors import EnpsInputError, EnpsRoadError
from pytest_enps.jsonfiles import (
    MAX_INTEGER_DIGITS,
    MAX_JSON_DEPTH,
    load_json_file,
    parse_json_text,
)


def _refusal(text: str) -> str:
    with pytest.raises(EnpsInputError) as caught:
        parse_json_text(text, "f.json")
    line = caught.value.one_line
    assert "\n" not in line
    assert len(line) < 300
    return line


def test_nesting_is_read_to_the_limit_and_refused_one_level_deeper() -> None:
    deepest = "[" * MAX_JSON_DEPTH + "]" * MAX_JSON_DEPTH
    assert parse_json_text(deepest, "f.json") is not None
    deeper = "[" * (MAX_JSON_DEPTH + 1) + "]" * (MAX_JSON_DEPTH + 1)
    assert (
        _refusal(deeper) == f"f.json:1:{MAX_JSON_DEPTH + 1}: JSON nests more than 100 levels deep"
    )
    # objects count as much as lists; brackets inside strings do not count at all
    assert "nests more than" in _refusal('{"a": ' * 101 + "1" + "}" * 101)
    assert parse_json_text('["' + "[" * 500 + '"]', "f.json") == ["[" * 500]


def test_ten_thousand_brackets_are_one_line_not_a_recursion_error() -> None:
    assert _refusal("[" * 10_000).startswith("f.json:1:101: JSON nests")


def test_integers_up_to_the_float_range_are_read_longer_ones_refused() -> None:
    assert parse_json_text("[" + "9" * MAX_INTEGER_DIGITS + "]", "f.json") == [
        int("9" * MAX_INTEGER_DIGITS)
    ]
    line = _refusal('{"w":\n  -' + "1" * (MAX_INTEGER_DIGITS + 1) + "}")
    assert line == "f.json:2:3: integer of 309 digits: at most 308 (the float range) are read"
    assert "integer of 5,000 digits" in _refusal("[" + "1" * 5000 + "]")  # past int()'s 4,300


def test_decimals_beyond_the_float_range_and_nan_are_refused() -> None:
    assert parse_json_text("[1.7e308]", "f.json") == [1.7e308]
    assert _refusal("[1, 1e309]") == "f.json:1:5: number 1e309 is beyond the float range"
    assert _refusal('{"x": NaN}') == "f.json:1:7: NaN is not a JSON number (write a finite number)"
    assert _refusal("[-Infinity]").startswith("f.json:1:2: -Infinity is not")


def test_a_duplicate_key_is_refused_at_its_second_occurrence() -> None:
    text = '{"a": {"x": 1, "y": 2},\n "b": {"x": 3},\n "a": 4}'
    assert _refusal(text) == 'f.json:3:2: key "a" appears twice in one object'
    # equal keys in different objects are fine
    assert parse_json_text('[{"x": 1}, {"x": 2}]', "f.json") == [{"x": 1}, {"x": 2}]


def test_syntax_errors_are_located_and_a_bom_is_skipped() -> None:
    assert _refusal('{"a": 1,\n "b" 2}') == "f.json:2:6: invalid JSON: Expecting ':' delimiter"
    assert parse_json_text('\ufeff{"a": 1}', "f.json") == {"a": 1}


def test_the_callers_error_kind_is_raised() -> None:
    with pytest.raises(EnpsRoadError):
        parse_json_text("[NaN]", "road.json", error=EnpsRoadError)


def test_files_are_read_through_the_package_reader(tmp_path: Path) -> None:
    good = tmp_path / "a.json"
    good.write_text('{"a": [1, 2]}')
    assert load_json_file(good) == {"a": [1, 2]}
    bad = tmp_path / "b.json"
    bad.write_bytes(b'{"a": "\xff"}')
    with pytest.raises(EnpsInputError, match=r"b\.json: not a UTF-8 text file"):
        load_json_file(bad)
    if sys.platform != "win32":
        fifo = tmp_path / "pipe.json"
        os.mkfifo(fifo)
        with pytest.raises(EnpsInputError, match="named pipe"):
            load_json_file(fifo)


def test_the_writer_is_strict_atomic_and_reads_back(tmp_path: Path) -> None:
    from pytest_enps.jsonfiles import json_text, load_json_file, write_json

    document = {"a": [1, 2.5, None], "b": "ü"}
    assert json_text(document, indent=None) == '{"a": [1, 2.5, null], "b": "\\u00fc"}\n'
    write_json(tmp_path / "d.json", document)
    assert load_json_file(tmp_path / "d.json") == document
    text = (tmp_path / "d.json").read_text()
    assert text.startswith('{\n  "a": [\n    1,')  # indented by 2
    assert text.endswith('"b": "\\u00fc"\n}\n')  # one final newline
    write_json(tmp_path / "d.json", document, indent=None)  # a campaign's thousands of tests
    assert (tmp_path / "d.json").read_text() == json_text(document, indent=None)
    for bad in (float("nan"), float("inf")):
        with pytest.raises(ValueError, match="JSON compliant"):
            write_json(tmp_path / "bad.json", {"x": bad})
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.json"]  # nothing half-written
