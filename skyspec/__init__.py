"""skyspec: a ground station for PX4/MAVLink multirotors (natural language -> STL -> MILP plan -> verified flight).

Installed, the rooms are this package's subpackages (`skyspec.missions`, `.planner`, `.translator`, `.sitl`,
`.gcs`: setuptools' package-dir mapping in pyproject.toml), so nothing generic lands in site-packages. In a
source checkout the rooms stay in the top-level folders beside this one; the path below reaches them there, so
that a checkout (a git worktree with `PYTHONPATH=.`) runs its own code rather than the installed one.
"""
from pathlib import Path as _Path

_ROOMS = ("missions", "planner", "translator", "sitl", "gcs")
_here = _Path(__file__).resolve().parent
_checkout = _here.parent
if not (_here / "gcs").is_dir() and (_checkout / "pyproject.toml").is_file() \
        and all((_checkout / room / "__init__.py").is_file() for room in _ROOMS):
    __path__.append(str(_checkout))
