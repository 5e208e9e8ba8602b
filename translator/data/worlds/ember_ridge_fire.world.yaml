# Wildfire on a ridge: a fire line to the north, a flank to the east, an evacuation road along
# the west edge; 3-D (the pylon is short enough to overfly).
name: ember_ridge_fire
origin: {lat: 38.9105, lon: -120.3712, alt: 1450.0}
dt: 1.0
workspace: {x: [0, 200], y: [0, 200], z: [0, 120]}
start: {position: [8, 8, 30], velocity: [0, 0, 0]}
vehicle: m300_sim
regions:
  - {name: evacuation_road, kind: corridor, box: {x: [0, 40], y: [0, 200]}}
  - {name: incident_command_post, kind: home, box: {x: [2, 14], y: [2, 14]}}
  - {name: crew_check_point, kind: authorization, box: {x: [20, 32], y: [60, 72]}}
  - {name: fire_camp_helipad, kind: landing, box: {x: [2, 14], y: [100, 112]}}
  - {name: north_lookout_tower, kind: waypoint, box: {x: [22, 30], y: [170, 178]}}
  - {name: south_lookout_tower, kind: waypoint, box: {x: [150, 158], y: [20, 28]}}
  - {name: north_fire_front, kind: search, box: {x: [60, 140], y: [150, 190]}}
  - {name: east_flank, kind: search, box: {x: [160, 195], y: [100, 145]}}
  - {name: spot_fire, kind: target, box: {x: [100, 110], y: [100, 110], z: [0, 40]}}
  - {name: water_tank, kind: target, box: {x: [60, 68], y: [40, 48]}}
  - {name: retardant_drop_zone, kind: goal, box: {x: [120, 140], y: [120, 140]}}
  - {name: tanker_flight_path, kind: no_fly, box: {x: [50, 200], y: [85, 95]}}
  - {name: power_line_pylon, kind: obstacle, box: {x: [80, 86], y: [20, 26], z: [0, 45]}}
  - {name: fire_area_boundary, kind: geofence, box: {x: [0, 200], y: [0, 200], z: [0, 120]}}
