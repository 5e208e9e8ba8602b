# Lost-hiker search in a pine forest, flown flat at 40 m (2-D). The logging road is a diagonal
# corridor from the ranger station to the north-east; the culvert bridge and the old sawmill lie on it.
# Written for the freeform_new6 evaluation set.
name: blackpine_forest
origin: {lat: 44.0703, lon: -71.6840, alt: 450.0}
dt: 1.0
workspace: {x: [0, 300], y: [0, 300], z: [0, 120]}
planar_altitude: 40.0
start: {position: [10, 10], velocity: [0, 0]}
vehicle: m300_sim
regions:
  - name: ranger_station
    kind: home
    aliases: [ranger base, base]
    box: {x: [0, 20], y: [0, 20]}
  - name: logging_road
    kind: corridor
    aliases: [logging track]
    polygon: [[0, 0], [30, 0], [300, 230], [300, 260], [270, 260], [0, 30]]
  - name: culvert_bridge
    kind: waypoint
    box: {x: [80, 90], y: [60, 75]}
  - name: old_sawmill
    kind: search
    aliases: [sawmill]
    box: {x: [140, 160], y: [120, 135]}
  - name: last_seen_point
    kind: target
    aliases: [LKP, last known position]
    box: {x: [220, 235], y: [120, 135]}
  - name: north_clearing
    kind: search
    box: {x: [40, 90], y: [230, 280]}
  - name: beaver_pond
    kind: search
    aliases: [the pond]
    polygon: [[180, 20], [240, 20], [210, 70]]
  - name: ravine_trail
    kind: search
    box: {x: [250, 290], y: [40, 100]}
  - name: east_trailhead
    kind: waypoint
    box: {x: [280, 298], y: [270, 290]}
  - name: west_trailhead
    kind: waypoint
    box: {x: [2, 18], y: [150, 165]}
  - name: fire_lookout
    kind: goal
    aliases: [lookout tower]
    box: {x: [120, 130], y: [250, 262]}
  - name: medevac_helispot
    kind: landing
    aliases: [helispot, HLZ]
    box: {x: [110, 125], y: [170, 185]}
  - name: hunting_lodge
    kind: restricted
    aliases: [the lodge]
    box: {x: [190, 230], y: [200, 240]}
  - name: lodge_gate
    kind: authorization
    box: {x: [170, 180], y: [180, 190]}
  - name: eagle_nest_buffer
    kind: no_fly
    aliases: [eagle nest]
    box: {x: [150, 190], y: [60, 100]}
  - name: power_line_crossing
    kind: obstacle
    aliases: [power line]
    polygon: [[0, 200], [100, 190], [100, 198], [0, 208]]
