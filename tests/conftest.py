import os
from pathlib import Path

import pytest

from locations import EXAMPLES

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")


@pytest.fixture
def examples() -> Path:
    return EXAMPLES
