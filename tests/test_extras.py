"""A verb whose room's extra is not installed names the pip install, never a traceback (issue 20); the
module -> extra table agrees with pyproject.toml. `.ci/extras` installs each extra for real (CI)."""
import json
import os
import re
import subprocess
import sys
import tomllib
from importlib.metadata import packages_distributions
from pathlib import Path

import pytest

from skyspec.gcs.cli.extras import EXTRA_OF, missing

ROOT = Path(__file__).resolve().parent.parent
TASK1 = ROOT / "missions" / "examples" / "task1.mission.yaml"


def skyspec_without(modules, *argv):
    """`skyspec ARGV` in a fresh interpreter where importing any of ``modules`` fails."""
    code = (f"import sys\nfor m in {list(modules)!r}: sys.modules[m] = None\n"
            "from skyspec.gcs.cli import main\nsys.exit(main(sys.argv[1:]))")
    env = os.environ | {"PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True, env=env,
                          timeout=300)


@pytest.mark.slow   # a fresh interpreter each
def test_help_lists_a_verb_whose_room_is_missing_with_the_extra_to_install():
    r = skyspec_without(["jsbsim"], "--help")
    assert r.returncode == 0, r.stderr
    assert re.search(r"sitl\s+\(unavailable: pip install 'skyspec\[sitl\]'\)", r.stdout)
    assert "Traceback" not in r.stderr


@pytest.mark.slow   # a fresh interpreter each
def test_calling_that_verb_is_one_located_error_with_any_arguments():
    r = skyspec_without(["jsbsim"], "sitl", "--world", "x.yaml", "--json")
    assert r.returncode == 1 and "Traceback" not in r.stderr
    out = json.loads(r.stdout)
    assert out == {"error": "skyspec sitl needs the Python package 'jsbsim', which is not installed",
                   "where": "sitl", "expected": "pip install 'skyspec[sitl]'", "exit_code": 1}


@pytest.mark.slow   # a fresh interpreter each
def test_a_lazy_import_in_a_handler_names_its_extra_too():
    r = skyspec_without(["pyscipopt"], "plan", "--mission", str(TASK1), "--json")
    assert r.returncode == 1 and "Traceback" not in r.stderr
    assert json.loads(r.stdout)["expected"] == "pip install 'skyspec[planner]'"


def test_a_missing_skyspec_module_is_a_bug_not_an_extra():
    assert missing("plan", ModuleNotFoundError("x", name="skyspec.planner.nothing")) is None
    assert missing("plan", ModuleNotFoundError("x", name="jsbsim.core")).expected == "pip install 'skyspec[sitl]'"


def _closure(extras, name):
    """The distributions extra ``name`` installs, following skyspec[...] references."""
    out = set()
    for req in extras[name]:
        m = re.match(r"skyspec\[([^\]]+)\]", req)
        if m:
            for other in m.group(1).split(","):
                out |= _closure(extras, other.strip())
        else:
            out.add(re.split(r"[<>=!~ ;\[]", req, maxsplit=1)[0].lower().replace("_", "-"))
    return out


@pytest.mark.parametrize("module", sorted(EXTRA_OF))
def test_the_named_extra_installs_the_module(module):
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    dists = {d.lower().replace("_", "-") for d in packages_distributions().get(module, [])}
    assert dists, f"{module} is not installed in the dev environment"
    assert dists & _closure(extras, EXTRA_OF[module]), (module, EXTRA_OF[module], dists)
