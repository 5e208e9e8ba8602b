"""The station's embedded SITL vehicle in a process of its own. At 10x real time its physics
(JSBSim) and MAVLink loop keep a thread busy that holds the GIL most of the time; in the GUI
process the window felt that as stalls of up to 280 ms during the flight (measured:
docs/benchmarks.md, the station's event loop). "spawn", as gcs.worker: a fork of a process that
runs Qt and MAVSDK threads is not safe."""
from __future__ import annotations

import multiprocessing as mp

from skyspec.missions.world import World

STOP_S = 5.0


def _serve(world: World, port: int, speed: float | None, stop) -> None:
    from .verify import Disturbance, start_sitl
    vehicle = start_sitl(world, port, Disturbance(), speed)
    try:
        stop.wait()
    finally:
        vehicle.stop()


class SitlProcess:
    """The project's SITL vehicle at the world's home, sending MAVLink to 127.0.0.1:port, until
    ``stop`` (the vehicle falls silent as a real one would)."""

    def __init__(self, world: World, port: int, speed: float | None):
        ctx = mp.get_context("spawn")
        self._stop = ctx.Event()
        self._process = ctx.Process(target=_serve, args=(world, port, speed, self._stop), name="embedded-sitl",
                                    daemon=True)
        self._process.start()

    def stop(self) -> None:
        """Stop the vehicle and wait for its process; terminate it if it does not end in time."""
        self._stop.set()
        self._process.join(STOP_S)
        if self._process.is_alive():
            self._process.terminate()
            self._process.join(STOP_S)
