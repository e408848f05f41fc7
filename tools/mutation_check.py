#!/usr/bin/env python
"""Mutation check: plant curated physics bugs one at a time and see which tests catch them.

    python tools/mutation_check.py                      # every mutation in tools/mutations.py
    python tools/mutation_check.py --only "r0 doubled"  # by name (substring)
    python tools/mutation_check.py --tests-from 0708773 # another commit's tests against the same bugs
    python tools/mutation_check.py --list               # the list, and whether every pattern still matches

For each mutation in `tools/mutations.py` the tool copies the tree to a
temporary directory, applies the mutation's exact replacements there, runs
the test selection with PYTHONPATH pointing at the copy and its own numba
cache, and records which tests failed.  It prints a Markdown table (planted
bug, tests that caught it, whether a test whose purpose names it was among
them) and exits 1 if a bug survived or escaped its purpose tests.  First it
runs the unmutated copy: a test that fails there is left out of the verdicts.

Why not mutmut or cosmic-ray: they generate thousands of operator mutants,
most equivalent or outside the physics, and every mutant of a numba kernel
needs a fresh compile (~10 s) before a ~60 s test selection; mutmut 3 also
rewrites each function into a Python trampoline that numba's njit cannot
compile.  A short curated list of physics bugs, kept current by exact
patterns that must match once, fits this project.

Numba caches: a mutation of a file with @njit code runs with an empty
cache (a full compile: `mjtire._jit` makes every compiled file's edit stale
the whole package's cache anyway); other mutations reuse the baseline's
cache (the copy keeps its path).  Not for
CI: a full run took 40 minutes on two shared cores (2026-12-16).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from mutations import MUTATIONS, Mutation  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
# Test files with no physics to break (plumbing, plotting, the friction theory's own code).
NOT_PHYSICS = {"test_cli.py", "test_io.py", "test_models.py", "test_plot.py", "test_progress.py", "test_recording.py",
               "test_scenarios.py", "test_theory.py"}
IGNORE = shutil.ignore_patterns(".git", "__pycache__", "*.egg-info", ".pytest_cache", ".hypothesis", ".ruff_cache",
                                "results", "out", "*.rrd")


@dataclass
class Outcome:
    failed: list[str] = field(default_factory=list)
    passed: int = 0
    seconds: float = 0.0
    note: str = ""


def stale_patterns(tree: Path, muts: list[Mutation]) -> list[str]:
    """Each edit's old text must occur exactly once in its file."""
    problems = []
    for m in muts:
        text = (tree / m.file).read_text()
        for old, _ in m.edits:
            n = text.count(old)
            if n != 1:
                problems.append(f"{m.name}: {old!r} occurs {n} times in {m.file}")
    return problems


def has_numba(path: Path) -> bool:
    text = path.read_text()
    return "@njit" in text or "numba" in text


def run_tests(tree: Path, selection: list[str], cache: Path, timeout: float, quick: bool = False) -> Outcome:
    xml = cache.parent / f"{cache.name}.xml"
    env = dict(os.environ, PYTHONPATH=str(tree), NUMBA_CACHE_DIR=str(cache), PYTHONDONTWRITEBYTECODE="1")
    cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-o", "addopts=", f"--junitxml={xml}",
           *(["-m", "not slow"] if quick else []), *selection]
    t0 = time.perf_counter()
    try:
        subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return Outcome(["(timeout)"], 0, time.perf_counter() - t0, f"timed out after {timeout:.0f} s")
    out = Outcome(seconds=time.perf_counter() - t0)
    if not xml.is_file():
        return Outcome(["(no test report)"], 0, out.seconds, "pytest wrote no report (collection crashed?)")
    for case in ET.parse(xml).getroot().iter("testcase"):
        path = case.get("classname", "").replace(".", "/")
        test_id = f"{Path(path).name}.py::{case.get('name')}"
        if case.find("failure") is not None or case.find("error") is not None:
            out.failed.append(test_id)
        elif case.find("skipped") is None:
            out.passed += 1
    xml.unlink()
    return out


def purpose_hit(m: Mutation, failed: list[str]) -> bool:
    return any(f.split("[")[0] == p for f in failed for p in m.purpose)


def purpose_present(m: Mutation, tree: Path) -> bool:
    for p in m.purpose:
        file, _, name = p.partition("::")
        f = tree / "tests" / file
        if f.is_file() and f"def {name}(" in f.read_text():
            return True
    return False


def short(failed: list[str]) -> str:
    """Failed test ids grouped by test (parameters counted)."""
    groups: dict[str, int] = {}
    for f in failed:
        key = f.split("[")[0]
        groups[key] = groups.get(key, 0) + 1
    return ", ".join(f"{k}" + (f" (x{n})" if n > 1 else "") for k, n in groups.items()) or "**nothing**"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", action="append", default=[], help="run mutations whose name contains this (repeatable)")
    ap.add_argument("--tests-from", metavar="REV", help="use the tests/ directory of this git revision")
    ap.add_argument("--select", nargs="+", help="test files or node ids to run (default: the physics test files)")
    ap.add_argument("--quick", action="store_true", help="leave out the tests marked slow")
    ap.add_argument("--timeout", type=float, default=1200.0, help="seconds per test run (a timeout counts as caught)")
    ap.add_argument("--list", action="store_true", help="list the mutations and check their patterns, run nothing")
    ap.add_argument("--keep", action="store_true", help="keep the temporary directory")
    args = ap.parse_args(argv)

    muts = [m for m in MUTATIONS if not args.only or any(s in m.name for s in args.only)]
    work = Path(tempfile.mkdtemp(prefix="mjtire-mutation-"))
    tree = work / "tree"
    shutil.copytree(REPO, tree, ignore=IGNORE)
    if args.tests_from:
        shutil.rmtree(tree / "tests")
        archive = subprocess.run(["git", "-C", str(REPO), "archive", args.tests_from, "tests"], capture_output=True, check=True)
        subprocess.run(["tar", "-x", "-C", str(tree)], input=archive.stdout, check=True)
    try:
        problems = stale_patterns(tree, muts)
        if args.list:
            for i, m in enumerate(muts, 1):
                print(f"{i:2d}. {m.name} ({m.file}) -> {', '.join(m.purpose)}")
        if problems:
            print("stale mutations (update tools/mutations.py):\n  " + "\n  ".join(problems), file=sys.stderr)
            return 2
        if args.list:
            return 0
        selection = args.select or sorted(f"tests/{p.name}" for p in (tree / "tests").glob("test_*.py")
                                          if p.name not in NOT_PHYSICS)
        probe = subprocess.run([sys.executable, "-c", "import mjtire; print(mjtire.__file__)"], cwd=tree,
                               env=dict(os.environ, PYTHONPATH=str(tree)), capture_output=True, text=True)
        if not probe.stdout.strip().startswith(str(tree)):
            print(f"the copy's mjtire is not the one imported: {probe.stdout.strip()}", file=sys.stderr)
            return 2
        print(f"tree {tree}; tests: {' '.join(selection)}", flush=True)
        base_cache = work / "numba-base"
        base = run_tests(tree, selection, base_cache, args.timeout, args.quick)
        print(f"baseline: {base.passed} passed, {len(base.failed)} failed in {base.seconds:.0f} s "
              f"{('(left out: ' + short(base.failed) + ')') if base.failed else ''}", flush=True)
        broken = set(base.failed)
        rows = []
        for i, m in enumerate(muts, 1):
            path = tree / m.file
            original, stat = path.read_text(), path.stat()
            text = original
            for old, new in m.edits:
                text = text.replace(old, new)
            cache = work / f"numba-{i}"
            if not has_numba(path):
                shutil.copytree(base_cache, cache)
            try:
                path.write_text(text)
                res = run_tests(tree, selection, cache, args.timeout, args.quick)
            finally:
                path.write_text(original)
                os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))
                shutil.rmtree(cache, ignore_errors=True)
            failed = [f for f in res.failed if f not in broken]
            verdict = ("yes" if purpose_hit(m, failed) else "NO") if purpose_present(m, tree) else "n/a"
            rows.append((m, failed, verdict))
            print(f"[{i}/{len(muts)}] {m.name}: {len(failed)} failed in {res.seconds:.0f} s; purpose {verdict}"
                  f"{'; ' + res.note if res.note else ''}", flush=True)
        print("\n| # | planted bug | file | caught by | purpose test caught it |\n|---|---|---|---|---|")
        for i, (m, failed, verdict) in enumerate(rows, 1):
            print(f"| {i} | {m.name} | {Path(m.file).name} | {short(failed)} | {verdict} |")
        survived = [m.name for m, failed, _ in rows if not failed]
        escaped = [m.name for m, _, v in rows if v == "NO"]
        print(f"\n{len(rows) - len(survived)}/{len(rows)} caught; survived: {survived or 'none'}; "
              f"missed by their purpose tests: {escaped or 'none'}")
        return 1 if survived or escaped else 0
    finally:
        if args.keep:
            print(f"kept {work}")
        else:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
