import os
from pathlib import Path

import pytest

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "missions" / "examples"
# The project's shared folder (data, benchmarks) sits beside the checkout unless told otherwise.
SHARED = Path(os.environ.get("SKYSPEC_SHARED", ROOT.parent / "shared"))
VALIDATION = SHARED / "data" / "uav-nl2stl" / "validation.jsonl"


@pytest.fixture
def examples() -> Path:
    return EXAMPLES
