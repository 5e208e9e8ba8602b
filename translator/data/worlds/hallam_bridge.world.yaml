# Suspension-bridge inspection over an estuary (3-D). The road deck runs east-west along y 64-76;
# the two tower tops, the anchor blocks and the midspan clamp lie north of it, the pier footing,
# fender wall and maintenance gantry south of it. Written for the freeform_new6 evaluation set.
name: hallam_bridge
origin: {lat: 53.7159, lon: -0.4470, alt: 20.0}
dt: 1.0
workspace: {x: [0, 260], y: [0, 140], z: [0, 90]}
start: {position: [10, 10, 25], velocity: [0, 0, 0]}
vehicle: m300_sim
regions:
  - name: south_bank_compound
    kind: home
    aliases: [compound, base]
    box: {x: [0, 20], y: [0, 20], z: [0, 40]}
  - name: downstream_lane
    kind: corridor
    aliases: [downstream corridor]
    box: {x: [0, 260], y: [0, 50], z: [10, 60]}
  - name: central_pier_footing
    kind: search
    aliases: [pier footing]
    box: {x: [122, 138], y: [40, 50], z: [10, 20]}
  - name: south_fender_wall
    kind: search
    box: {x: [60, 100], y: [30, 40], z: [10, 25]}
  - name: west_tower_top
    kind: target
    aliases: [west saddle]
    box: {x: [74, 86], y: [80, 92], z: [60, 75]}
  - name: east_tower_top
    kind: target
    aliases: [east saddle]
    box: {x: [174, 186], y: [80, 92], z: [60, 75]}
  - name: west_anchorage
    kind: waypoint
    aliases: [west anchor block]
    box: {x: [5, 25], y: [78, 95], z: [5, 30]}
  - name: east_anchorage
    kind: waypoint
    aliases: [east anchor block]
    box: {x: [235, 255], y: [78, 95], z: [5, 30]}
  - name: midspan_cable_clamp
    kind: goal
    aliases: [midspan clamp]
    box: {x: [125, 135], y: [80, 90], z: [40, 55]}
  - name: bridge_control_room
    kind: authorization
    aliases: [control room]
    box: {x: [25, 40], y: [0, 15], z: [0, 30]}
  - name: maintenance_gantry
    kind: restricted
    box: {x: [140, 170], y: [50, 62], z: [15, 27]}
  - name: rescue_boat_deck
    kind: landing
    aliases: [rescue boat]
    box: {x: [200, 215], y: [10, 20], z: [0, 15]}
  - name: road_deck
    kind: obstacle
    box: {x: [0, 260], y: [64, 76], z: [28, 34]}
  - name: toll_plaza
    kind: no_fly
    box: {x: [220, 260], y: [110, 140]}
  - name: yacht_moorings
    kind: no_fly
    box: {x: [160, 200], y: [0, 25]}
