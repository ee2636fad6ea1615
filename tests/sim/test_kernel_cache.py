"""The episode loop inlines the P-system step of another file (psystem/_flat.py), and numba's
disk cache checks a cached function against its own file only: the loop carries a digest of
the step's file in its closure, which numba's cache index hashes, so a stale copy of the step
is never loaded.  Proved on the real loop (its key is the file's digest, and another key is
another cache entry) and end to end on two small files (without the key numba loads the stale
code; with it, the fresh)."""

from __future__ import annotations

import importlib
import sys
import uuid
from pathlib import Path
from typing import Any, cast

from pytest_enps.psystem import _flat
from pytest_enps.sim import _kernel

STEP = """
from pathlib import Path

from pytest_enps.psystem._flat import jit, source_key

KEY = source_key(Path(__file__))


@jit
def step(x):
    return x + {increment}
"""
LOOP = """
from {step} import KEY, jit, step


@jit
def plain(x):  # numba's default: checked against this file only
    return step(x)


def _keyed(key):
    @jit
    def keyed(x):
        if key < 0:
            return -1.0
        return step(x)

    return keyed


keyed = _keyed(KEY)
"""


def test_the_episode_loop_s_cache_key_is_the_step_file_s_digest() -> None:
    episode = cast(Any, _kernel.episode)
    assert [cell.cell_contents for cell in episode.py_func.__closure__] == [_flat.SOURCE_KEY]
    assert _flat.source_key(Path(_flat.__file__)) == _flat.SOURCE_KEY
    assert _flat.SOURCE_KEY >= 0  # the loop's `step_key < 0` test never fires
    codegen, signature = episode.targetctx.codegen(), ("any signature",)
    key = episode._cache._index_key(signature, codegen)
    other = cast(Any, _kernel._keyed_episode(_flat.SOURCE_KEY + 1))
    changed = other._cache._index_key(signature, codegen)
    assert key[:2] == changed[:2]  # the same signature, machine and bytecode ...
    assert key[2][0] == changed[2][0]
    assert key[2][1] != changed[2][1]  # ... another closure: another cache entry


def _load(folder: Path, step: str, loop: str) -> Any:
    for name in (step, loop):
        sys.modules.pop(name, None)
    importlib.invalidate_caches()
    return importlib.import_module(loop)


def test_a_changed_step_file_is_compiled_again_where_numba_alone_loads_stale_code(
    tmp_path: Path,
) -> None:
    tag = uuid.uuid4().hex[:8]
    step, loop = f"enps_cache_step_{tag}", f"enps_cache_loop_{tag}"
    (tmp_path / f"{step}.py").write_text(STEP.format(increment="1.0"))
    (tmp_path / f"{loop}.py").write_text(LOOP.format(step=step))
    sys.path.insert(0, str(tmp_path))
    try:
        first = _load(tmp_path, step, loop)
        assert (first.plain(1.0), first.keyed(1.0)) == (2.0, 2.0)  # compiled, cached on disk
        (tmp_path / f"{step}.py").write_text(STEP.format(increment="10.0"))
        again = _load(tmp_path, step, loop)  # a new process would see just this
        assert again.keyed(1.0) == 11.0  # the key changed: compiled afresh
        # numba's own check would have run the old step (if this fails, numba now tracks
        # the files a function inlines, numba issue #1833, and the key could go)
        assert again.plain(1.0) == 2.0
    finally:
        sys.path.remove(str(tmp_path))
        for name in (step, loop):
            sys.modules.pop(name, None)
