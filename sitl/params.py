"""The PX4 parameters the vehicle uses, with PX4's names, types, defaults and ranges."""
from __future__ import annotations

import struct
from dataclasses import dataclass

REAL32, INT32 = 9, 6     # MAV_PARAM_TYPE


@dataclass(frozen=True)
class ParamDef:
    name: str
    default: float
    lo: float
    hi: float
    type: int = REAL32


DEFS = [
    ParamDef("MIS_TAKEOFF_ALT", 2.5, 0.0, 80.0),
    ParamDef("MPC_XY_CRUISE", 5.0, 0.5, 20.0),
    ParamDef("MPC_XY_VEL_MAX", 12.0, 0.5, 20.0),
    ParamDef("MPC_ACC_HOR", 2.0, 0.5, 8.0),
    ParamDef("MPC_JERK_AUTO", 4.0, 1.0, 80.0),      # m/s^3: jerk of the auto modes' setpoint
    ParamDef("MPC_XY_TRAJ_P", 0.5, 0.1, 1.0),       # share of MPC_ACC_HOR used to turn at a waypoint
    ParamDef("MPC_Z_V_AUTO_UP", 3.0, 0.5, 6.0),
    ParamDef("MPC_Z_V_AUTO_DN", 1.5, 0.5, 5.0),
    ParamDef("MPC_TKO_SPEED", 1.5, 0.5, 5.0),
    ParamDef("MPC_LAND_SPEED", 0.7, 0.2, 3.0),
    ParamDef("NAV_ACC_RAD", 2.0, 0.05, 200.0),
    ParamDef("NAV_MC_ALT_RAD", 0.8, 0.05, 200.0),   # m: vertical acceptance of a waypoint
    ParamDef("RTL_RETURN_ALT", 30.0, 0.0, 150.0),
    ParamDef("RTL_DESCEND_ALT", 10.0, 2.0, 100.0),
    ParamDef("GF_ACTION", 2, 0, 5, INT32),          # 0 none, 1 warning, 2 hold, 3 return, 4 terminate, 5 land
    ParamDef("GF_MAX_VER_DIST", 0.0, 0.0, 10000.0),   # 0: off
    ParamDef("MIS_DIST_1WP", 900.0, 0.0, 10000.0),    # m: first waypoint at most this far from home (0: off)
    ParamDef("MIS_DIST_WPS", 10000.0, 0.0, 100000.0),  # m: consecutive waypoints at most this far apart (0: off)
    ParamDef("NAV_DLL_ACT", 2, 0, 3, INT32),        # data-link loss: 0 off, 1 hold, 2 return, 3 land
    ParamDef("COM_DL_LOSS_T", 10, 1, 300, INT32),   # s
    ParamDef("COM_OF_LOSS_T", 1.0, 0.0, 60.0),      # s
    ParamDef("COM_DISARM_LAND", 2.0, -1.0, 20.0),
    ParamDef("COM_DISARM_PRFLT", 10.0, -1.0, 60.0),
    ParamDef("BAT_LOW_THR", 0.15, 0.12, 0.5),
    ParamDef("BAT_CRIT_THR", 0.07, 0.05, 0.5),
    ParamDef("BAT_EMERGEN_THR", 0.05, 0.03, 0.5),
    ParamDef("MAV_SYS_ID", 1, 1, 250, INT32),
    ParamDef("MAV_TYPE", 2, 0, 40, INT32),
    # Read by QGroundControl's PX4 plugin to show a set-up, calibrated quadrotor without RC.
    ParamDef("SYS_AUTOSTART", 4001, 4001, 4001, INT32),     # generic quadrotor X
    ParamDef("SYS_HITL", 0, 0, 0, INT32),
    ParamDef("COM_RC_IN_MODE", 4, 0, 4, INT32),             # 4: RC disabled (a GCS-only vehicle)
    ParamDef("CAL_ACC0_ID", 1310988, 1310988, 1310988, INT32),
    ParamDef("CAL_GYRO0_ID", 1310988, 1310988, 1310988, INT32),
    ParamDef("CAL_MAG0_ID", 197388, 197388, 197388, INT32),
]


class Params:
    def __init__(self):
        self.defs = {d.name: d for d in DEFS}
        self.names = [d.name for d in DEFS]
        self.values = {d.name: float(d.default) for d in DEFS}

    def __getitem__(self, name: str) -> float:
        return self.values[name]

    def set(self, name: str, value: float) -> bool:
        """False (and no change) for unknown names and out-of-range or non-finite values."""
        d = self.defs.get(name)
        if d is None or value != value or not d.lo <= value <= d.hi:
            return False
        if d.type == INT32 and value != int(value):
            return False
        self.values[name] = float(int(value)) if d.type == INT32 else float(value)
        return True

    # PX4 sends integers byte-wise in the float field (MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE).
    def encode(self, name: str) -> float:
        d = self.defs[name]
        if d.type == INT32:
            return struct.unpack("<f", struct.pack("<i", int(self.values[name])))[0]
        return self.values[name]

    def decode(self, name: str, raw: float, ptype: int) -> float:
        if ptype == INT32 or (name in self.defs and self.defs[name].type == INT32 and ptype in (0, INT32)):
            return float(struct.unpack("<i", struct.pack("<f", raw))[0])
        return raw
