"""Identity checks before a real vehicle flies: is the vehicle at the link the one, and in the
place, that the mission was verified for? A mission verified around one home and flown from
another flies the right shape in the wrong place; a fixed-wing or rover flies none of it."""
from __future__ import annotations

import numpy as np

from skyspec.missions.errors import SkyspecError
from skyspec.missions.geodesy import GeoPoint, LocalFrame

HOME_TOLERANCE_M = 10.0      # horizontal: consumer GNSS (a few m) plus where the vehicle was set down
HOME_ALT_TOLERANCE_M = 30.0  # vertical: GNSS altitude and the world's origin altitude disagree more
# MAV_TYPE values of the multirotors the vehicle profiles describe (MAVLink common.xml)
MULTIROTOR = {2: "quadrotor", 3: "coaxial helicopter", 13: "hexarotor", 14: "octorotor", 15: "tricopter",
              29: "dodecarotor", 35: "decarotor"}
AUTOPILOT_PX4 = 12


class PreflightError(SkyspecError):
    """The connected vehicle is not the one the mission was verified for: nothing was sent."""

    exit_code = 1


def check_vehicle(home: GeoPoint, expected: GeoPoint, heartbeat: dict | None, url: str) -> dict:
    """Refuse unless the vehicle reports a PX4 multirotor whose home is the verified mission's
    home within the tolerances. Returns what was checked (for the log)."""
    if heartbeat is None:
        raise PreflightError("the vehicle sent no HEARTBEAT naming its type", where=url,
                             expected="a PX4 multirotor")
    kind = MULTIROTOR.get(int(heartbeat.get("type", -1)))
    if kind is None:
        raise PreflightError(f"the vehicle is MAV_TYPE {heartbeat.get('type')}, not a multirotor: the mission was "
                             "verified for a multirotor", where=url, expected="MAV_TYPE " + ", ".join(
                                 f"{k} ({v})" for k, v in sorted(MULTIROTOR.items())))
    if int(heartbeat.get("autopilot", -1)) != AUTOPILOT_PX4:
        raise PreflightError(f"the vehicle's autopilot is MAV_AUTOPILOT {heartbeat.get('autopilot')}, not PX4: the "
                             "mission's items and modes are PX4's", where=url, expected="MAV_AUTOPILOT_PX4 (12)")
    d = LocalFrame(expected).to_enu(np.array([home.lat]), np.array([home.lon]), np.array([home.alt])).reshape(3)
    horizontal, vertical = float(np.hypot(d[0], d[1])), float(d[2])
    if horizontal > HOME_TOLERANCE_M or abs(vertical) > HOME_ALT_TOLERANCE_M:
        raise PreflightError(f"the vehicle's home ({home.lat:.7f}, {home.lon:.7f}, {home.amsl:.1f} m AMSL) is "
                             f"{horizontal:.1f} m horizontally and {vertical:+.1f} m vertically from the home the "
                             f"mission was verified for ({expected.lat:.7f}, {expected.lon:.7f}, {expected.amsl:.1f} m AMSL)",
                             where=url, expected=f"within {HOME_TOLERANCE_M:g} m horizontally and "
                                                 f"{HOME_ALT_TOLERANCE_M:g} m vertically")
    return {"type": kind, "autopilot": "PX4", "home_offset_m": round(horizontal, 2), "home_alt_offset_m": round(vertical, 2)}
