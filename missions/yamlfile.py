"""YAML reading that remembers where every value came from, so errors name file:line:col."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from .errors import InputError


@dataclass
class Located:
    """Plain Python data plus the source position of every field path."""

    data: Any
    marks: dict[tuple, tuple[int, int]]
    source: str

    def where(self, path: tuple) -> str:
        p = path
        while p and p not in self.marks:
            p = p[:-1]
        line, col = self.marks.get(p, (1, 1))
        return f"{self.source}:{line}:{col}"


def field_name(path: tuple) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "<document>"


def _convert(node: yaml.Node, path: tuple, marks: dict, source: str) -> Any:
    marks[path] = (node.start_mark.line + 1, node.start_mark.column + 1)
    if isinstance(node, yaml.MappingNode):
        out: dict = {}
        for k, v in node.value:
            key = yaml.safe_load(yaml.serialize(k)) if not isinstance(k, yaml.ScalarNode) else k.value
            if key in out:
                raise InputError(f"duplicate key {key!r}", where=f"{source}:{k.start_mark.line + 1}:{k.start_mark.column + 1}",
                                 expected="each key once")
            marks[path + (key,)] = (k.start_mark.line + 1, k.start_mark.column + 1)
            out[key] = _convert(v, path + (key,), marks, source)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_convert(v, path + (i,), marks, source) for i, v in enumerate(node.value)]
    # Scalars: resolve with the safe constructor so numbers and booleans become Python values.
    return yaml.SafeLoader(yaml.serialize(node)).get_single_data() if node.tag != "tag:yaml.org,2002:str" else node.value


def load_located(path: str | Path) -> Located:
    path = Path(path)
    source = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("file not found", where=source) from None
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"cannot read file: {e}", where=source) from None
    return loads_located(text, source)


def loads_located(text: str, source: str) -> Located:
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f"{source}:{mark.line + 1}:{mark.column + 1}" if mark else source
        raise InputError(f"not valid YAML: {getattr(e, 'problem', e)}", where=where) from None
    marks: dict = {}
    if node is None:
        raise InputError("empty file", where=source, expected="a YAML mapping")
    return Located(_convert(node, (), marks, source), marks, source)
