"""YAML reading that remembers where every value came from, so errors name file:line:col."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from yaml.constructor import SafeConstructor

from .errors import InputError


@dataclass
class Located:
    """Plain Python data plus the source position of every field path."""

    data: Any
    marks: dict[tuple, tuple[int, int]]
    source: str

    def where(self, path: tuple) -> str:
        """'file:line:col' of the value at ``path`` (or of its closest located parent)."""
        p = path
        while p and p not in self.marks:
            p = p[:-1]
        line, col = self.marks.get(p, (1, 1))
        return f"{self.source}:{line}:{col}"


def field_name(path: tuple) -> str:
    """A path of keys and indices as a field name: ('regions', 2, 'box') -> 'regions[2].box'."""
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "<document>"


# Limits that keep hostile files from hanging or exhausting the station. World and mission
# files are hand-written and small: the largest example is a few kilobytes.
MAX_FILE_BYTES = 1 << 20     # 1 MiB
MAX_DEPTH = 64               # nesting of mappings and lists
MAX_VALUES = 200_000         # values after alias expansion (a "billion laughs" expands past this)
_TAGS = {None, "!"} | {f"tag:yaml.org,2002:{t}" for t in ("str", "int", "float", "bool", "null", "seq", "map")}


def _at(source: str, mark) -> str:
    return f"{source}:{mark.line + 1}:{mark.column + 1}" if mark else source


def _scan(text: str, source: str) -> None:
    """Walk the event stream (no recursion, no expansion) and refuse what the composer would
    overflow on or what no world needs: deep nesting, custom tags."""
    depth = 0
    for ev in yaml.parse(text, Loader=yaml.SafeLoader):
        tag = getattr(ev, "tag", None)
        if tag not in _TAGS:
            raise InputError(f"YAML tag {tag!r} is not allowed", where=_at(source, ev.start_mark),
                             expected="plain YAML values (text, numbers, lists, mappings)")
        if isinstance(ev, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
            depth += 1
            if depth > MAX_DEPTH:
                raise InputError(f"nested deeper than {MAX_DEPTH} levels", where=_at(source, ev.start_mark),
                                 expected="a world or mission file")
        elif isinstance(ev, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
            depth -= 1


class _Converter:
    """Nodes -> plain data with every field's position; aliases expand within a budget and
    an alias to its own ancestor is refused."""

    def __init__(self, source: str):
        self.source = source
        self.marks: dict[tuple, tuple[int, int]] = {}
        self.values = 0
        self.open: set[int] = set()
        self.scalars = SafeConstructor()

    def fail(self, msg: str, node: yaml.Node, expected: str | None = None) -> InputError:
        return InputError(msg, where=_at(self.source, node.start_mark), expected=expected)

    def convert(self, node: yaml.Node, path: tuple) -> Any:
        self.values += 1
        if self.values > MAX_VALUES:
            raise self.fail(f"the document expands to more than {MAX_VALUES} values (YAML aliases)", node,
                            expected="a world or mission file without alias bombs")
        self.marks[path] = (node.start_mark.line + 1, node.start_mark.column + 1)
        if isinstance(node, yaml.ScalarNode):
            try:
                return node.value if node.tag == "tag:yaml.org,2002:str" else self.scalars.construct_object(node)
            except yaml.YAMLError as e:
                raise self.fail(f"bad value {node.value!r}: {getattr(e, 'problem', e)}", node) from None
        if id(node) in self.open:
            raise self.fail("a YAML alias refers to a value that contains it (a recursive structure)", node)
        self.open.add(id(node))
        try:
            if isinstance(node, yaml.SequenceNode):
                return [self.convert(v, path + (i,)) for i, v in enumerate(node.value)]
            out: dict = {}
            for k, v in node.value:
                if not isinstance(k, yaml.ScalarNode):
                    raise self.fail("a mapping key must be a plain name, not a list or mapping", k,
                                    expected="key: value")
                key = k.value
                if key in out:
                    raise self.fail(f"duplicate key {key!r}", k, expected="each key once")
                self.marks[path + (key,)] = (k.start_mark.line + 1, k.start_mark.column + 1)
                out[key] = self.convert(v, path + (key,))
            return out
        finally:
            self.open.discard(id(node))


def load_located(path: str | Path) -> Located:
    """Read a YAML file with the line and column of every value (InputError for a bad file)."""
    path = Path(path)
    source = str(path)
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise InputError(f"file of {size} bytes is larger than {MAX_FILE_BYTES}", where=source,
                             expected="a world or mission file under 1 MiB")
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("file not found", where=source) from None
    except UnicodeDecodeError as e:
        raise InputError(f"not UTF-8 text (byte {e.start})", where=source, expected="a UTF-8 YAML file") from None
    except OSError as e:
        raise InputError(f"cannot read file: {e.strerror or e}", where=source) from None
    return loads_located(text, source)


def loads_located(text: str, source: str) -> Located:
    """Parse YAML text with the line and column of every value; ``source`` names it in errors."""
    if len(text) > MAX_FILE_BYTES:
        raise InputError(f"text of {len(text)} characters is longer than {MAX_FILE_BYTES}", where=source)
    try:
        _scan(text, source)
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        raise InputError(f"not valid YAML: {getattr(e, 'problem', None) or e}", where=_at(source, mark)) from None
    if node is None:
        raise InputError("empty file", where=source, expected="a YAML mapping")
    conv = _Converter(source)
    data = conv.convert(node, ())
    return Located(data, conv.marks, source)
