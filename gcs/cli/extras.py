"""Which extra of pyproject.toml installs a module a verb needs: a missing one is a clear error that names
the ``pip install`` to run (an extra installed alone, `.ci/extras`), never a traceback."""
from __future__ import annotations

import sys

from skyspec.missions.errors import SkyspecError

# Top-level import name -> the extra that installs it (pyproject.toml's [project.optional-dependencies]).
EXTRA_OF = {
    "pyscipopt": "planner", "matplotlib": "planner",
    "torch": "translator", "transformers": "translator", "safetensors": "translator", "tokenizers": "translator",
    "peft": "translator", "sacrebleu": "translator", "tqdm": "translator", "all_minilm_l6_v2": "translator",
    "text_to_num": "translator",
    "jsbsim": "sitl", "pymavlink": "sitl",
    "mavsdk": "gcs", "mcap": "gcs", "mcap_protobuf": "gcs", "foxglove_schemas_protobuf": "gcs", "google": "gcs",
    "PySide6": "gcs", "pyqtgraph": "gcs",
    "pocketsphinx": "speech", "soundfile": "speech", "sounddevice": "speech", "scipy": "speech",
    "ray": "regress", "threadpoolctl": "regress",
}


class MissingExtra(SkyspecError):
    """A verb needs a package its installation lacks (exit 1)."""


def missing(verb: str, e: ModuleNotFoundError) -> MissingExtra | None:
    """The error for ``skyspec VERB`` failing on ``e``; None when ``e`` is not a third-party package
    (a missing skyspec module is a bug, not an installation to mend)."""
    top = (e.name or "").split(".")[0]
    if getattr(sys, "frozen", False) and top:   # a bundle (make bundle) carries what it was built with, no pip
        return MissingExtra(f"skyspec {verb} needs {e.name!r}, which this bundle was built without", where=verb,
                            expected="the full bundle: make bundle (SKYSPEC_BUNDLE_TRANSLATOR=0 leaves the "
                                     "translator out)")
    if not top or top == "skyspec":
        return None
    extra = EXTRA_OF.get(top, "all")
    return MissingExtra(f"skyspec {verb} needs the Python package {top!r}, which is not installed", where=verb,
                        expected=f"pip install 'skyspec[{extra}]'")
