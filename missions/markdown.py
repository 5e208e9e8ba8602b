"""The benchmarks write their results into sections of a markdown file (docs/benchmarks.md)."""
from __future__ import annotations

import re
from pathlib import Path


def replace_section(path: Path, heading: str, section: str) -> None:
    """Replace the ``## `` section of ``path`` whose heading line starts with ``heading`` (up to the
    next ``## `` heading) with ``section``, which starts with its own heading; append it if absent
    (to a new file if there is none yet: a benchmark run is never lost to a missing file)."""
    doc = path.read_text() if path.exists() else ""
    m = re.search(r"^" + re.escape(heading) + r".*?(?=^## |\Z)", doc, re.S | re.M)
    section = section.rstrip() + "\n\n"
    path.write_text(doc[:m.start()] + section + doc[m.end():] if m
                    else (doc.rstrip() + "\n\n" if doc.strip() else "") + section)
