"""One exception root for the project. Every room subclasses these."""
from __future__ import annotations


class SkyspecError(Exception):
    """Root of every error skyspec raises on purpose.

    `where` names the place (``file:line:col``, ``stl:col`` or a field path) and
    `expected` says what would have been accepted.
    """

    exit_code = 1

    def __init__(self, message: str, where: str | None = None, expected: str | None = None):
        self.message = message
        self.where = where
        self.expected = expected
        super().__init__(str(self))

    def __str__(self) -> str:
        text = f"{self.where}: {self.message}" if self.where else self.message
        if self.expected:
            text += f" (expected {self.expected})"
        return text


class InputError(SkyspecError):
    """Bad input from the operator: exit code 2."""

    exit_code = 2


class STLSyntaxError(InputError):
    pass


class WorldError(InputError):
    pass


class UnknownRegionError(InputError):
    def __init__(self, name: str, candidates: list[str], where: str | None = None):
        self.name = name
        self.candidates = candidates
        hint = f"; close matches: {', '.join(candidates)}" if candidates else ""
        super().__init__(f"unknown region {name!r}{hint}", where=where,
                         expected="a region name or alias of the world")


class HorizonError(InputError):
    pass
