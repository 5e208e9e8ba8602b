"""The map (pyqtgraph, the world's local ENU metres): regions filled and labelled by kind, the
geofence, home, the planned path with time ticks, the compiled waypoints, the flown path of the
verification, the live vehicle with its heading and trail; pan and zoom with the mouse, a scale
bar, and the lat/lon under the cursor."""
from __future__ import annotations

import math

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QPointF, Qt
from PySide6.QtGui import QBrush, QColor, QPen, QPolygonF
from PySide6.QtWidgets import QGraphicsPolygonItem, QLabel, QVBoxLayout, QWidget

from skyspec.missions import mission_items as mi
from skyspec.missions.compile import item_local
from skyspec.missions.world import World

KIND_COLORS = {"obstacle": "#c0392b", "no_fly": "#e67e22", "geofence": "#2c3e50", "home": "#27ae60",
               "goal": "#2980b9", "target": "#2980b9", "search": "#16a085", "waypoint": "#8e44ad",
               "corridor": "#7f8c8d", "authorization": "#d4ac0d", "restricted": "#a04000", "landing": "#1e8449"}
HIGHLIGHT = "#f1c40f"
TICK_S = 10.0          # a time tick on the planned path every this many seconds


class MapView(QWidget):
    """The top-view map: the world's regions by kind, plan, mission waypoints, flown path and the vehicle."""
    def __init__(self, world: World, parent=None):
        super().__init__(parent)
        pg.setConfigOptions(antialias=True)
        self.plot = pg.PlotWidget(background="w")
        self.plot.setAspectLocked(True)
        self.plot.showGrid(x=True, y=True, alpha=0.15)
        self.plot.setLabel("bottom", "east", units="m")
        self.plot.setLabel("left", "north", units="m")
        self.readout = QLabel("lat/lon: -")
        lay = QVBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        lay.addWidget(self.plot, 1)
        lay.addWidget(self.readout)
        self.trail: list[tuple[float, float]] = []
        self._region_items: dict[str, QGraphicsPolygonItem] = {}
        self.planned = pg.PlotDataItem(pen=pg.mkPen("#2c3e50", width=2))
        # the long polylines (a flight of hundreds of samples, redrawn at 10 Hz) paint without
        # antialiasing: it triples their paint time on the GUI thread
        self.flown = pg.PlotDataItem(pen=pg.mkPen("#e74c3c", width=2, style=Qt.DashLine), antialias=False)
        self.waypoints = pg.ScatterPlotItem(symbol="s", size=9, brush=pg.mkBrush("#ffffff"),
                                            pen=pg.mkPen("#2c3e50", width=1.5))
        self.trail_item = pg.PlotDataItem(pen=pg.mkPen("#8e44ad", width=2.5), antialias=False)
        self.vehicle = pg.ArrowItem(angle=90, headLen=18, tipAngle=35, brush="#8e44ad", pen=None)
        self.vehicle.setVisible(False)
        self._ticks: list[pg.TextItem] = []
        self.set_world(world)
        self.plot.scene().sigMouseMoved.connect(self._mouse_moved)

    # ------------------------------------------------------------------ the world

    def set_world(self, world: World) -> None:
        """Draw a world's workspace and regions, clearing everything else."""
        self.world = world
        self.plot.clear()
        self._region_items.clear()
        lo, hi = world.lo, world.hi
        fence = QGraphicsPolygonItem(QPolygonF([QPointF(lo[0], lo[1]), QPointF(hi[0], lo[1]),
                                                QPointF(hi[0], hi[1]), QPointF(lo[0], hi[1])]))
        pen = QPen(QColor(KIND_COLORS["geofence"]), 2, Qt.DashLine)
        pen.setCosmetic(True)
        fence.setPen(pen)
        self.plot.addItem(fence)
        for r in world.regions:
            item = QGraphicsPolygonItem(QPolygonF([QPointF(x, y) for x, y in r.shape.vertices]))
            color = QColor(KIND_COLORS.get(r.kind, "#34495e"))
            fill = QColor(color)
            fill.setAlpha(20 if r.kind == "geofence" else 90)
            item.setBrush(QBrush(fill))
            item.setPen(self._pen(color, 1.2))
            self.plot.addItem(item)
            self._region_items[r.name] = item
            cx, cy = np.mean(np.asarray(r.shape.vertices), axis=0)
            label = pg.TextItem(f"{r.name}\n{r.kind}", color=color.darker(150), anchor=(0.5, 0.5))
            label.setPos(float(cx), float(cy))
            self.plot.addItem(label)
        home = pg.ScatterPlotItem([world.start.p[0]], [world.start.p[1]], symbol="star", size=16,
                                  brush=pg.mkBrush(KIND_COLORS["home"]), pen=pg.mkPen("k"))
        self.plot.addItem(home)
        h = pg.TextItem("home", color="#1e8449", anchor=(0, 1))
        h.setPos(world.start.p[0] + 1, world.start.p[1] + 1)
        self.plot.addItem(h)
        for item in (self.planned, self.flown, self.waypoints, self.trail_item, self.vehicle):
            self.plot.addItem(item)
        self._ticks = []
        self.scale = pg.ScaleBar(size=_nice_length((hi[0] - lo[0]) / 5), suffix="m")
        self.scale.setParentItem(self.plot.getViewBox())
        self.scale.anchor((1, 1), (1, 1), offset=(-20, -20))
        self.plot.setRange(xRange=(lo[0], hi[0]), yRange=(lo[1], hi[1]), padding=0.05)

    @staticmethod
    def _pen(color: QColor, width: float) -> QPen:
        pen = QPen(color, width)
        pen.setCosmetic(True)
        return pen

    def highlight(self, names) -> None:
        """Outline the regions the current STL names."""
        names = set(names)
        for name, item in self._region_items.items():
            r = self.world.find(name)
            base = QColor(KIND_COLORS.get(r.kind, "#34495e"))
            item.setPen(self._pen(QColor(HIGHLIGHT), 4) if name in names else self._pen(base, 1.2))

    @property
    def highlighted(self) -> set[str]:
        """The regions outlined now (those the current STL names)."""
        return {n for n, item in self._region_items.items() if item.pen().color() == QColor(HIGHLIGHT)}

    # ------------------------------------------------------------------ mission

    def show_plan(self, p: np.ndarray | None, t: np.ndarray | None = None) -> None:
        """Draw the planned path (with time ticks when ``t`` is given); None clears it."""
        for tick in self._ticks:
            self.plot.removeItem(tick)
        self._ticks = []
        if p is None:
            self.planned.setData([], [])
            return
        self.planned.setData(p[:, 0], p[:, 1])
        if t is not None:
            for ts in np.arange(TICK_S, t[-1] + 1e-9, TICK_S):
                k = int(np.argmin(np.abs(t - ts)))
                tick = pg.TextItem(f"{ts:.0f} s", color="#2c3e50", anchor=(0, 0))
                tick.setPos(float(p[k, 0]), float(p[k, 1]))
                self.plot.addItem(tick)
                self._ticks.append(tick)

    def show_mission(self, mission: mi.WaypointMission | None) -> None:
        """Draw the mission's waypoints in the world's frame; None clears them."""
        if mission is None:
            self.waypoints.setData([], [])
            return
        pts = [item_local(self.world, mission.home, it) for it in mission.items
               if it.lat or it.lon]
        pts = np.asarray(pts).reshape(-1, 3)
        self.waypoints.setData(pts[:, 0], pts[:, 1])

    def show_flown(self, p: np.ndarray | None) -> None:
        """Draw the flown path; None clears it."""
        self.flown.setData([], []) if p is None else self.flown.setData(p[:, 0], p[:, 1])

    # ------------------------------------------------------------------ vehicle

    def move_vehicle(self, x: float, y: float, heading_deg: float, trail: bool = True) -> None:
        """Move the vehicle's arrow (heading from north, clockwise), extending its trail when asked."""
        self.vehicle.setVisible(True)
        self.vehicle.setPos(x, y)
        if not math.isnan(heading_deg):
            # ArrowItem points along `angle` degrees from +x, counter-clockwise; a tip-first arrow
            # needs 180 more. Heading is from north, clockwise.
            self.vehicle.setStyle(angle=180 + (90 - heading_deg))
        if trail:
            self.trail.append((x, y))
            a = np.asarray(self.trail)
            self.trail_item.setData(a[:, 0], a[:, 1])

    def set_track(self, p: np.ndarray) -> None:
        """A whole track at once (a replayed log)."""
        self.trail = [tuple(map(float, q)) for q in p[:, :2]]
        self.trail_item.setData(p[:, 0], p[:, 1]) if len(p) else self.trail_item.setData([], [])

    def clear_trail(self) -> None:
        """Forget the vehicle's trail."""
        self.trail = []
        self.trail_item.setData([], [])

    # ------------------------------------------------------------------ cursor

    def _mouse_moved(self, pos) -> None:
        vb = self.plot.getViewBox()
        if not vb.sceneBoundingRect().contains(pos):
            return
        q = vb.mapSceneToView(pos)
        lat, lon, _ = self.world.frame.from_enu(np.array([q.x(), q.y(), 0.0]))
        self.readout.setText(f"lat {float(lat):.6f}  lon {float(lon):.6f}   (east {q.x():.1f} m, north {q.y():.1f} m)")


def _nice_length(x: float) -> float:
    """1, 2 or 5 times a power of ten, at most x."""
    e = 10 ** math.floor(math.log10(max(x, 1e-3)))
    return max(m * e for m in (1, 2, 5) if m * e <= x)
