# Dunmore castle: a heritage survey of a ruined castle and its grounds (3-D, the paper's
# simulation limits). Written for the freeform_new7 evaluation set.
name: dunmore_castle
description: Ruined castle, heritage survey flights from the visitor car park.
origin: {lat: 56.0343, lon: -3.8127, alt: 60.0}
dt: 1.0
workspace: {x: [0, 250], y: [0, 250], z: [0, 90]}
start: {position: [20, 225, 20], velocity: [0, 0, 0]}
vehicle: m300_sim
regions:
  - name: visitor_car_park
    kind: home
    aliases: [visitor car park, car park, parking lot, home, launch site]
    box: {x: [5, 45], y: [205, 245]}
  - name: west_ridge_path
    kind: corridor
    aliases: [west ridge path, ridge path, the ridge]
    box: {x: [0, 50], y: [20, 248]}
  - name: well_house
    kind: waypoint
    aliases: [well house, the well, old well]
    box: {x: [10, 40], y: [40, 65]}
  - name: gatehouse
    kind: authorization
    aliases: [gate house, ticket office]
    box: {x: [65, 90], y: [180, 205]}
  - name: great_keep
    kind: target
    aliases: [great keep, the keep, keep]
    box: {x: [110, 150], y: [110, 150], z: [0, 70]}
  - name: north_tower
    kind: target
    aliases: [north tower, northern tower]
    box: {x: [120, 140], y: [185, 205], z: [0, 60]}
  - name: south_tower
    kind: target
    aliases: [south tower, southern tower]
    box: {x: [120, 140], y: [30, 50], z: [0, 60]}
  - name: east_curtain_wall
    kind: search
    aliases: [east curtain wall, east wall, curtain wall]
    box: {x: [190, 205], y: [60, 180], z: [0, 45]}
  - name: chapel_ruins
    kind: search
    aliases: [chapel ruins, the chapel, old chapel]
    box: {x: [60, 95], y: [60, 100]}
  - name: tiltyard
    kind: landing
    aliases: [tilt yard, tiltyard landing zone, the lz]
    box: {x: [200, 240], y: [10, 50]}
  - name: beacon_hill
    kind: goal
    aliases: [beacon hill, the beacon, hilltop]
    box: {x: [215, 245], y: [210, 245]}
  - name: falcon_mews
    kind: no_fly
    aliases: [falcon mews, the mews, falconry, bird of prey centre]
    box: {x: [165, 205], y: [205, 240]}
  - name: tearoom_terrace
    kind: no_fly
    aliases: [tearoom terrace, tea room, cafe terrace]
    box: {x: [60, 100], y: [125, 160]}
  - name: restoration_crane
    kind: obstacle
    aliases: [restoration crane, the crane, tower crane]
    box: {x: [160, 175], y: [120, 135], z: [0, 75]}
