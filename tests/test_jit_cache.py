"""numba's disk cache of the compiled kernels follows every compiled source file of the package.

numba keys a cached function by its own file's content only; a function
inlined or called from another file is baked into the cached machine code.
Without `mjtire._jit`'s stamp, editing (or upgrading) the friction law but
not the kernel's file left the kernel running the old law from its cache.
"""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

OUTER = """
from mjtire._jit import njit
from .inner import g


@njit
def f():
    return g()
"""

INNER = """
from mjtire._jit import njit


@njit(inline="always")
def g():
    return {value}
"""


def _run(pkg_parent: Path) -> tuple[float, int]:
    """f() and its cache hits, in a fresh interpreter."""
    code = "import pkgx.outer as o; v = o.f(); print(v, sum(o.f.stats.cache_hits.values()))"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(pkg_parent), str(ROOT)])}
    env.pop("NUMBA_CACHE_DIR", None)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    value, hits = out.stdout.split()
    return float(value), int(hits)


@pytest.mark.slow
def test_editing_an_inlined_function_in_another_file_recompiles_its_caller(tmp_path):
    pkg = tmp_path / "pkgx"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "outer.py").write_text(textwrap.dedent(OUTER))
    (pkg / "inner.py").write_text(textwrap.dedent(INNER.format(value="1.0")))
    assert _run(tmp_path) == (1.0, 0)  # compiled and saved
    assert _run(tmp_path) == (1.0, 1)  # loaded from the cache: caching still works
    (pkg / "inner.py").write_text(textwrap.dedent(INNER.format(value="2.0")))
    assert _run(tmp_path) == (2.0, 0)  # the caller's cache is stale: compiled afresh
    assert _run(tmp_path) == (2.0, 1)
