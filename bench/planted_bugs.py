"""A planted-bug round: plausible one-line bugs in core code (sim, search, report, roads), each
planted alone, against the tests that cover it.

    python bench/planted_bugs.py --ref HEAD          # a copy of HEAD (git archive)
    python bench/planted_bugs.py --ref main          # the same bugs against main's tests
    python bench/planted_bugs.py --in-place --tests-at main   # this tree, only main's tests
    python bench/planted_bugs.py --ref HEAD --only floor-single novelty-at-threshold

A bug is *caught* when the selected tests fail with it planted (a run that times out is
reported as such, not as caught).  Each bug names the test files that cover its module; a file
missing at a ref (a test added later) is left out there, so two refs are compared on the same
bugs and the same rule.  A copy comes from ``git archive``; ``--in-place`` plants in this
working tree instead (its compiled-loop cache is warm: a fresh copy first compiles the numba
kernel, minutes on a loaded machine) and puts every file back, timestamp included; it refuses
to start with uncommitted changes.  The tests must pass without a bug (``--clean``).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tarfile
import tempfile
import time
from dataclasses import dataclass
from io import BytesIO
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# the most specific files first: with -x a caught bug ends the run sooner (the order cannot
# change whether it is caught)
SIM = ("tests/sim/test_border.py", "tests/sim/test_episode.py", "tests/sim/test_compiled.py",
       "tests/sim/test_batch.py")  # fmt: skip
GENOMES = ("tests/search/test_thresholds.py", "tests/search/test_genomes.py")
SHRINK = ("tests/search/test_thresholds.py", "tests/search/test_shrink.py")
CASE = ("tests/report/test_case_status.py", "tests/report/test_pieces.py")
OBJECTIVES = ("tests/search/test_thresholds.py", "tests/search/test_objectives.py")
CAMPAIGN = ("tests/search/test_thresholds.py", "tests/search/test_campaign.py")
ROADS = ("tests/roads/test_validity.py", "tests/roads/test_road.py", "tests/roads/test_genomes.py")


@dataclass(frozen=True)
class Bug:
    name: str
    path: str
    old: str
    new: str
    tests: tuple[str, ...]


BUGS = [
    Bug("floor-single", "pytest_enps/sim/episode.py",
        "frac = max(frac, 1e-12) if near else frac", "frac = frac", SIM),
    Bug("floor-compiled", "pytest_enps/sim/_kernel.py",
        "                frac = 1e-12\n", "                frac = frac\n", SIM),
    Bug("floor-lockstep", "pytest_enps/sim/batch.py",
        "frac[i] = max(f, 1e-12) if pack.grid.occupied[gcell[i]] else f", "frac[i] = f", SIM),
    Bug("border-slack", "pytest_enps/sim/episode.py",
        "        if clearance < 0.0:\n", "        if clearance < -1e-4:\n", SIM),
    Bug("novelty-at-threshold", "pytest_enps/search/genomes.py",
        "return bool(np.any(novelty < self.threshold))",
        "return bool(np.any(novelty <= self.threshold))", GENOMES),
    Bug("length-tolerance", "pytest_enps/search/genomes.py",
        "shared += abs(length_a - length_b) <= length_tolerance",
        "shared += abs(length_a - length_b) < length_tolerance", GENOMES),
    Bug("index-tolerance", "pytest_enps/search/genomes.py",
        "(np.abs(value - mine) <= self.tolerance)", "(np.abs(value - mine) < self.tolerance)",
        GENOMES),
    Bug("shrink-any-failure", "pytest_enps/search/shrink.py",
        "e if (e.outcome, failure_kind(e.description)) == kind else None",
        'e if e.outcome in ("FAIL", "ERROR") else None', SHRINK),
    Bug("error-shown-as-pass", "pytest_enps/report/case.py",
        'for status in ("ERROR", "FAIL", "INVALID"):', 'for status in ("FAIL", "INVALID"):',
        CASE),
    Bug("error-badge", "pytest_enps/report/page.py",
        'known = status if status in ("PASS", "FAIL", "ERROR", "INVALID") else "NONE"',
        'known = status if status in ("PASS", "FAIL", "INVALID") else "NONE"', CASE),
    Bug("front-keeps-ties", "pytest_enps/search/objectives.py",
        "        if points[index][1] > best_second:", "        if points[index][1] >= best_second:",
        OBJECTIVES),
    Bug("own-neighbour", "pytest_enps/search/objectives.py",
        "distances[index, offset + index] = np.inf  # not its own neighbour",
        "distances[index, offset + index] = distances[index, offset + index]", OBJECTIVES),
    Bug("errors-are-distinct-failures", "pytest_enps/search/campaign.py",
        'if record["outcome"] != "FAIL" or record["descriptor"] is None:',
        'if record["outcome"] not in ("FAIL", "ERROR") or record["descriptor"] is None:',
        CAMPAIGN),
    Bug("errors-counted-as-failures", "pytest_enps/search/campaign.py",
        '"test_in_error": outcomes.count("ERROR"),', '"test_in_error": outcomes.count("FAIL"),',
        CAMPAIGN),
    Bug("resume-keeps-a-stale-test", "pytest_enps/search/outputs.py",
        "if match and int(match.group(1)) >= first:", "if match and int(match.group(1)) > first:",
        CAMPAIGN),
    Bug("too-many-points", "pytest_enps/roads/validity.py",
        "    if count > preset.max_points:", "    if count >= preset.max_points:", ROADS),
    Bug("radius-tolerance", "pytest_enps/roads/validity.py",
        "return 0 < radius < preset.min_radius * (1 - preset.radius_rtol)",
        "return 0 < radius < preset.min_radius * (1 + preset.radius_rtol)", ROADS),
]  # fmt: skip


def copy_of(ref: str, into: Path) -> Path:
    archive = subprocess.run(
        ["git", "-C", str(ROOT), "archive", "--format=tar", ref], capture_output=True, check=True
    ).stdout
    with tarfile.open(fileobj=BytesIO(archive)) as tar:
        tar.extractall(into, filter="data")
    return into


def at_ref(ref: str, path: str) -> bool:
    done = subprocess.run(["git", "-C", str(ROOT), "cat-file", "-e", f"{ref}:{path}"],
                          capture_output=True)  # fmt: skip
    return done.returncode == 0


def run_tests(
    tree: Path, tests: tuple[str, ...], timeout: float, tests_at: str | None = None
) -> tuple[bool | None, str]:
    """(passed, last line of pytest's output) of the ``tests`` that exist in ``tree`` (and at
    ``tests_at``); passed is None when the run timed out."""
    present = [t for t in tests if (tree / t).is_file()]
    if tests_at is not None:
        present = [t for t in present if at_ref(tests_at, t)]
    environment = {**os.environ, "PYTHONPATH": str(tree), "PYTHONDONTWRITEBYTECODE": "1"}
    command = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *present]
    try:
        done = subprocess.run(
            command, cwd=tree, env=environment, capture_output=True, text=True, timeout=timeout
        )
    except subprocess.TimeoutExpired:
        return None, f"timed out after {timeout:g} s"
    lines = [line for line in done.stdout.splitlines() if line.strip()]
    return done.returncode == 0, (lines[-1] if lines else done.stderr.strip()[-200:])


def plant(tree: Path, bug: Bug) -> str:
    path = tree / bug.path
    text = path.read_text()
    if text.count(bug.old) != 1:
        raise SystemExit(f"{bug.name}: the line to change is not in {bug.path} exactly once")
    path.write_text(text.replace(bug.old, bug.new))
    return text


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ref", default="HEAD")
    parser.add_argument("--only", nargs="*", default=None, help="bug names")
    parser.add_argument("--clean", action="store_true", help="run every selection bug-free first")
    parser.add_argument("--timeout", type=float, default=900.0)
    parser.add_argument("--in-place", action="store_true", help="plant in this working tree")
    parser.add_argument("--tests-at", default=None, help="run only test files present at REF")
    args = parser.parse_args()
    bugs = [b for b in BUGS if args.only is None or b.name in args.only]
    if args.in_place:
        dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--",
                                "pytest_enps"], capture_output=True, text=True).stdout  # fmt: skip
        if dirty.strip():
            raise SystemExit("uncommitted changes under pytest_enps/: commit them first")
    with tempfile.TemporaryDirectory(prefix="planted-") as folder:
        tree = ROOT if args.in_place else copy_of(args.ref, Path(folder))
        label = f"{'this tree' if args.in_place else args.ref}" + (
            f", tests of {args.tests_at}" if args.tests_at else ""
        )
        if args.clean:
            selection = tuple(sorted({t for bug in bugs for t in bug.tests}))
            passed, line = run_tests(tree, selection, args.timeout, args.tests_at)
            print(f"clean: {'pass' if passed else 'FAIL'} ({line})", flush=True)
            if not passed:
                return 1
        caught = timed_out = 0
        for bug in bugs:
            started = time.monotonic()
            stamp = (tree / bug.path).stat()
            original = plant(tree, bug)
            try:
                passed, line = run_tests(tree, bug.tests, args.timeout, args.tests_at)
            finally:  # the file as it was, to the timestamp: numba's cache then stays valid
                (tree / bug.path).write_text(original)
                os.utime(tree / bug.path, ns=(stamp.st_atime_ns, stamp.st_mtime_ns))
            caught += passed is False
            timed_out += passed is None
            verdict = {True: "missed", False: "caught", None: "timeout"}[passed]
            print(f"{bug.name:30} {verdict:7} {time.monotonic() - started:6.1f} s  {line}",
                  flush=True)  # fmt: skip
        print(f"{label}: {caught} of {len(bugs)} planted bugs caught ({timed_out} timed out)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
