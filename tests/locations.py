"""Where the tests find the repository's files (imported by the tests and conftest.py)."""
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "missions" / "examples"
