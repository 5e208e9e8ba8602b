"""Geofence: inclusion/exclusion polygons and circles in the local ENU plane (horizontal)."""
from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass(frozen=True)
class FencePolygon:
    vertices: tuple[tuple[float, float], ...]   # ENU x, y
    inclusion: bool


@dataclass(frozen=True)
class FenceCircle:
    center: tuple[float, float]
    radius: float
    inclusion: bool


@dataclass
class Geofence:
    polygons: list[FencePolygon] = field(default_factory=list)
    circles: list[FenceCircle] = field(default_factory=list)

    @property
    def empty(self) -> bool:
        return not self.polygons and not self.circles

    def breached(self, x: float, y: float) -> bool:
        """Outside any inclusion zone, or inside any exclusion zone."""
        for poly in self.polygons:
            if _inside(poly.vertices, x, y) != poly.inclusion:
                return True
        for c in self.circles:
            if (math.hypot(x - c.center[0], y - c.center[1]) <= c.radius) != c.inclusion:
                return True
        return False


def _inside(vertices, x: float, y: float) -> bool:
    """Even-odd ray casting (works for any simple polygon, either orientation)."""
    inside = False
    n = len(vertices)
    for i in range(n):
        x1, y1 = vertices[i]
        x2, y2 = vertices[(i + 1) % n]
        if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
            inside = not inside
    return inside
