"""JSBSim multirotor + PX4-style flight controller + MAVLink endpoint (pymavlink)."""
