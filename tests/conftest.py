import os
from pathlib import Path

import pytest

from locations import EXAMPLES

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")


def pytest_configure(config):
    """Every plan made in this process is checked between its samples (tests/keepout_check.py)."""
    import keepout_check
    try:
        keepout_check.install()
    except ImportError:        # the planner extra is not installed: no plans to check
        pass


@pytest.fixture
def examples() -> Path:
    return EXAMPLES
