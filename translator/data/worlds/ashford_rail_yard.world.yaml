# Railway maintenance yard (3-D): gantry, shed and sidings inspection for the evalset5 free-form set.
name: ashford_rail_yard
description: Rail depot with signal gantries, sheds and sidings; the service road runs along the south edge.
origin: {lat: 51.1405, lon: 0.8893, alt: 90.0}
dt: 1.0
workspace: {x: [0, 240], y: [0, 140], z: [0, 60]}
start: {position: [10, 10, 20], velocity: [0, 0, 0]}
vehicle: m300_sim
regions:
  - name: yard_office
    kind: home
    aliases: [yard office, the office, home, launch point]
    box: {x: [0, 20], y: [0, 20]}
  - name: service_road
    kind: corridor
    aliases: [service road, access road, the road along the south fence]
    box: {x: [0, 240], y: [0, 30]}
  - name: north_signal_gantry
    kind: target
    aliases: [north gantry, northern signal gantry]
    box: {x: [150, 160], y: [110, 120]}
  - name: south_signal_gantry
    kind: target
    aliases: [south gantry, southern signal gantry]
    box: {x: [150, 160], y: [15, 25]}
  - name: wagon_repair_shed
    kind: target
    aliases: [wagon shed, repair shed, wagon works]
    box: {x: [60, 80], y: [50, 70]}
  - name: carriage_wash_shed
    kind: target
    aliases: [carriage wash, wash shed, wash plant]
    box: {x: [200, 220], y: [5, 25]}
  - name: turntable_pit
    kind: search
    aliases: [turntable, the pit]
    box: {x: [100, 120], y: [60, 80]}
  - name: east_sidings
    kind: search
    aliases: [eastern sidings, east yard sidings]
    box: {x: [180, 230], y: [50, 100]}
  - name: west_sidings
    kind: search
    aliases: [western sidings, west yard sidings]
    box: {x: [20, 60], y: [90, 130]}
  - name: pedestrian_footbridge
    kind: waypoint
    aliases: [footbridge, foot bridge, the walkway bridge]
    box: {x: [40, 50], y: [35, 55]}
  - name: signal_box
    kind: authorization
    aliases: [signal box, signalbox, the signalman]
    box: {x: [90, 100], y: [5, 15]}
  - name: inspection_pad
    kind: landing
    aliases: [inspection pad, landing pad, the pad]
    box: {x: [225, 235], y: [5, 15]}
  - name: fuel_depot
    kind: no_fly
    aliases: [fuel depot, diesel depot, fuelling point]
    box: {x: [100, 140], y: [100, 140]}
  - name: overhead_line_mast
    kind: obstacle
    aliases: [overhead line mast, catenary mast, the OLE mast]
    box: {x: [120, 130], y: [32, 42], z: [0, 60]}
  - name: loco_crane
    kind: obstacle
    aliases: [locomotive crane, loco crane, the crane]
    box: {x: [130, 145], y: [60, 75], z: [0, 35]}
