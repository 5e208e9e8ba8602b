"""A specification bound to a world: the value that flows from translator to planner."""
from __future__ import annotations

from dataclasses import dataclass

from . import stl
from .errors import HorizonError, UnknownRegionError
from .regions import Region
from .world import World

ENVELOPE_VARS = frozenset({"z", "vx", "vy", "vz"})


@dataclass(frozen=True)
class Spec:
    """An STL formula whose atoms name regions of ``world`` (by their canonical names)."""

    formula: stl.Formula
    world: World
    text: str                      # what the operator or translator gave, verbatim
    horizon: int                   # planning horizon H in steps (>= the formula's own)

    def region(self, atom: str) -> Region:
        """The world region an atom of the formula names."""
        return self.world.region(atom)

    def role(self, leaf: stl.Formula) -> str:
        """Role of a leaf. Region atoms: their region's (obstacle / no-fly / geofence: 'safety').
        Linear predicates on altitude or velocity are the flight envelope (an altitude ceiling,
        a speed limit): 'safety'. Those on x and y alone are places to reach: 'task'."""
        if isinstance(leaf, stl.Atom):
            return self.region(leaf.name).role
        if isinstance(leaf, stl.Linear):
            return "safety" if any(v in ENVELOPE_VARS for v, _ in leaf.terms) else "task"
        return "task"

    def has_safety(self, node: stl.Formula) -> bool:
        """Whether a safety leaf lies under ``node`` (such a node is never relaxed)."""
        return any(self.role(n) == "safety" for n in _leaves(node))

    def all_safety(self, node: stl.Formula) -> bool:
        """Whether ``node`` is a safety requirement: it has leaves and all of them are safety."""
        leaves = _leaves(node)
        return bool(leaves) and all(self.role(n) == "safety" for n in leaves)

    @property
    def dataset(self) -> str:
        """The formula in the UAV-NL2STL dataset notation."""
        return stl.to_dataset(self.formula)

    @property
    def paper(self) -> str:
        """The formula in the paper's notation."""
        return stl.to_paper(self.formula)


def _leaves(node: stl.Formula) -> list[stl.Formula]:
    return [n for _, n in stl.walk(node) if isinstance(n, (stl.Atom, stl.Linear))]


def bind(formula: stl.Formula | str, world: World, horizon: int | None = None, source: str = "stl") -> Spec:
    """Resolve every atom to a world region (names and aliases, case-insensitive), rename it
    to the region's name, and check the bounds against the horizon."""
    text = formula if isinstance(formula, str) else stl.to_dataset(formula)
    f = stl.parse(formula, source) if isinstance(formula, str) else formula
    mapping: dict[str, str] = {}
    for name in stl.atoms(f):
        col = text.find(name)
        where = f"{source}:1:{col + 1}" if col >= 0 else source
        try:
            mapping[name] = world.region(name, where=where).name
        except UnknownRegionError:
            raise
    f = stl.rename_atoms(f, mapping)
    need = stl.horizon(f)
    if horizon is None:
        horizon = need
    if need > horizon:
        raise HorizonError(f"the formula needs {need} steps but the horizon is {horizon}", where=source,
                           expected=f"bounds within [0, {horizon}]")
    return Spec(f, world, text, horizon)
