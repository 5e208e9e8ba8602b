# St Brannock's Hospital: a general hospital with two helipads, 3-D (roofs at different heights).
# Written for freeform_new8 (an unseen evaluation set). Start on the launch lawn at 25 m,
# inside the service road corridor.
name: st_brannocks_hospital
origin: {lat: 50.3712, lon: -4.1426, alt: 95.0}
dt: 1.0
workspace: {x: [0, 240], y: [0, 200], z: [0, 80]}
start: {position: [20, 100, 25], velocity: [0, 0, 0]}
vehicle: m300_sim
regions:
  - name: drone_launch_lawn
    kind: home
    aliases: [launch lawn, home, base]
    box: {x: [5, 35], y: [85, 115], z: [0, 40]}
  - name: service_road
    kind: corridor
    aliases: [service road corridor, hospital service road]
    box: {x: [0, 240], y: [88, 112], z: [0, 50]}
  - name: ambulance_bay
    kind: target
    aliases: [ambulance entrance, A and E bay, emergency entrance]
    box: {x: [120, 140], y: [90, 110], z: [0, 12]}
  - name: generator_yard
    kind: goal
    aliases: [backup generators, generator compound]
    box: {x: [200, 230], y: [92, 108], z: [0, 20]}
  - name: rooftop_helipad
    kind: landing
    aliases: [roof pad, rooftop pad, tower pad]
    box: {x: [60, 80], y: [140, 160], z: [40, 55]}
  - name: ground_helipad
    kind: landing
    aliases: [ground pad, lower pad]
    box: {x: [160, 180], y: [20, 40], z: [0, 15]}
  - name: car_park_roof
    kind: search
    aliases: [multi storey roof, top deck of the car park, multi-storey car park roof]
    box: {x: [180, 235], y: [140, 190], z: [12, 30]}
  - name: maternity_wing_roof
    kind: waypoint
    aliases: [maternity roof, maternity wing]
    box: {x: [100, 140], y: [150, 190], z: [20, 35]}
  - name: surgical_wing_roof
    kind: waypoint
    aliases: [surgical roof, surgical wing]
    box: {x: [100, 140], y: [20, 60], z: [20, 35]}
  - name: security_gatehouse
    kind: authorization
    aliases: [gatehouse, security desk]
    box: {x: [5, 20], y: [20, 35], z: [0, 20]}
  - name: pharmacy_loading_dock
    kind: restricted
    aliases: [loading dock, pharmacy dock]
    box: {x: [60, 90], y: [20, 45], z: [0, 15]}
  - name: air_ambulance_approach
    kind: no_fly
    aliases: [helicopter approach path, approach lane]
    box: {x: [185, 240], y: [10, 60], z: [0, 80]}
  - name: main_tower_block
    kind: obstacle
    aliases: [main tower, tower block]
    box: {x: [55, 85], y: [135, 165], z: [0, 40]}
  - name: boiler_chimney
    kind: obstacle
    aliases: [chimney, boiler stack]
    box: {x: [40, 48], y: [50, 58], z: [0, 70]}
