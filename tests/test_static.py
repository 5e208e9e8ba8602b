"""The static checks CI runs: ruff on the whole repository, mypy on missions/ and planner/.

mypy sees the rooms under their installed names (``skyspec.missions``, ...): the source folders
are linked into build/typecheck/skyspec, the way the wheel's package-dir mapping lays them out,
so that ``from skyspec.missions import ...`` resolves to this checkout. Its cache is build/mypy."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
ROOMS = ("missions", "planner", "translator", "sitl", "gcs")
TYPED = ("missions", "planner")


def _tool(name: str) -> str:
    exe = Path(sys.executable).parent / name
    if not exe.exists():
        pytest.fail(f"{name} is not installed: pip install -e '.[dev]'")
    return str(exe)


def typecheck_tree() -> Path:
    """build/typecheck/skyspec: the package __init__ and one link per room."""
    pkg = ROOT / "build" / "typecheck" / "skyspec"
    pkg.mkdir(parents=True, exist_ok=True)
    for name, target in [("__init__.py", ROOT / "skyspec" / "__init__.py")] + [(r, ROOT / r) for r in ROOMS]:
        link = pkg / name
        if not (link.is_symlink() and link.resolve() == target.resolve()):
            if link.is_symlink() or link.exists():
                link.unlink()
            link.symlink_to(target)
    return pkg.parent


def test_ruff_is_clean():
    p = subprocess.run([_tool("ruff"), "check", "--no-cache", "."], cwd=ROOT, capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr


def test_mypy_is_clean_on_missions_and_planner():
    tree = typecheck_tree()
    args = [a for room in TYPED for a in ("-p", f"skyspec.{room}")]
    env = dict(os.environ, MYPYPATH=str(tree))
    p = subprocess.run([_tool("mypy"), *args], cwd=ROOT, capture_output=True, text=True, env=env, timeout=600)
    # name the checkout's files, not their links
    out = (p.stdout + p.stderr).replace(f"{tree.relative_to(ROOT)}/skyspec/", "")
    assert p.returncode == 0, out
