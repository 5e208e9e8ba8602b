# Carrick Bay refinery: a coastal oil refinery and tank farm under inspection (3-D, DJI M300
# published envelope). Written for the freeform_new7 evaluation set.
name: carrick_bay_refinery
description: Coastal oil refinery, routine and incident inspection flights from the control room pad.
origin: {lat: 55.7031, lon: -4.9012, alt: 12.0}
dt: 1.0
workspace: {x: [0, 400], y: [0, 300], z: [0, 120]}
start: {position: [15, 15, 30], velocity: [0, 0, 0]}
vehicle: m300
regions:
  - name: control_room_pad
    kind: home
    aliases: [control room pad, home pad, base, home]
    box: {x: [5, 30], y: [5, 30]}
  - name: pipe_rack_corridor
    kind: corridor
    aliases: [pipe rack, pipe track, pipe rack corridor]
    box: {x: [0, 240], y: [0, 40]}
  - name: security_gate
    kind: authorization
    aliases: [security gate, main gate, gatehouse]
    box: {x: [60, 80], y: [5, 25]}
  - name: pump_house
    kind: waypoint
    aliases: [pump house, pumphouse, pump station]
    box: {x: [180, 200], y: [10, 30]}
  - name: north_tank_farm
    kind: search
    aliases: [north tank farm, northern tanks, north tanks]
    box: {x: [200, 300], y: [200, 280], z: [0, 80]}
  - name: south_tank_farm
    kind: search
    aliases: [south tank farm, southern tanks, south tanks]
    box: {x: [200, 300], y: [60, 120], z: [0, 80]}
  - name: crude_distillation_unit
    kind: target
    aliases: [crude distillation unit, cdu, crude unit, distillation column]
    box: {x: [120, 160], y: [130, 170], z: [0, 100]}
  - name: jetty_head
    kind: goal
    aliases: [jetty head, end of the jetty, jetty]
    box: {x: [360, 395], y: [250, 290]}
  - name: fire_muster_point
    kind: landing
    aliases: [fire muster point, muster point, assembly point]
    box: {x: [30, 60], y: [250, 280]}
  - name: flare_stack
    kind: no_fly
    aliases: [flare stack, the flare, flare]
    box: {x: [340, 370], y: [140, 170]}
  - name: hydrogen_unit
    kind: no_fly
    aliases: [hydrogen unit, hydrogen plant, h2 unit]
    box: {x: [60, 110], y: [110, 180]}
  - name: cooling_tower
    kind: obstacle
    aliases: [cooling tower]
    box: {x: [100, 150], y: [220, 280], z: [0, 60]}
