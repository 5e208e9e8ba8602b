"""The station: CLI, vehicle link (MAVSDK), pre-flight verification, MCAP logbook, desktop UI."""
