# Music festival site (2-D, flown at 25 m): crowd safety and medical support for the evalset5 free-form set.
name: longmeadow_festival
description: Greenfield music festival; crowds and pyrotechnics are no-fly, the fire lane runs along the south edge.
origin: {lat: 52.0462, lon: -1.3710, alt: 140.0}
dt: 1.0
workspace: {x: [0, 300], y: [0, 300], z: [0, 60]}
planar_altitude: 25.0
start: {position: [20, 20], velocity: [0, 0]}
vehicle: m300_sim
regions:
  - name: production_office
    kind: home
    aliases: [production office, prod office, home, base]
    box: {x: [10, 30], y: [10, 30]}
  - name: fire_lane
    kind: corridor
    aliases: [fire lane, emergency lane, blue light route]
    box: {x: [0, 300], y: [0, 40]}
  - name: medevac_helipad
    kind: landing
    aliases: [medevac helipad, helipad, the pad, air ambulance pad]
    box: {x: [140, 160], y: [10, 30]}
  - name: east_gate
    kind: waypoint
    aliases: [east entrance, east gate entrance]
    box: {x: [275, 295], y: [10, 30]}
  - name: west_gate
    kind: waypoint
    aliases: [west entrance, west gate entrance]
    box: {x: [0, 15], y: [140, 160]}
  - name: medical_tent
    kind: target
    aliases: [medical tent, first aid tent, med tent, welfare tent]
    box: {x: [90, 110], y: [60, 80]}
  - name: lost_children_point
    kind: target
    aliases: [lost children point, lost kids tent, family welfare point]
    box: {x: [60, 75], y: [180, 195]}
  - name: backstage_compound
    kind: target
    aliases: [backstage, backstage compound, artist compound]
    box: {x: [150, 190], y: [240, 270]}
  - name: security_checkpoint
    kind: authorization
    aliases: [security checkpoint, security check, accreditation point]
    box: {x: [105, 120], y: [205, 220]}
  - name: blue_campsite
    kind: search
    aliases: [blue campsite, blue camping, blue field]
    box: {x: [20, 80], y: [220, 290]}
  - name: red_campsite
    kind: search
    aliases: [red campsite, red camping, red field]
    box: {x: [230, 290], y: [200, 290]}
  - name: north_car_park
    kind: search
    aliases: [north car park, north parking, car park north]
    box: {x: [110, 200], y: [285, 300]}
  - name: south_car_park
    kind: search
    aliases: [south car park, south parking, car park south]
    box: {x: [200, 270], y: [45, 90]}
  - name: main_stage_crowd
    kind: no_fly
    aliases: [main stage crowd, main stage, crowd pit, the crowd]
    box: {x: [130, 210], y: [120, 200]}
  - name: fireworks_launch_site
    kind: no_fly
    aliases: [fireworks launch site, fireworks site, pyro zone]
    box: {x: [20, 60], y: [60, 100]}
  - name: ferris_wheel
    kind: obstacle
    aliases: [ferris wheel, big wheel, the wheel]
    box: {x: [240, 260], y: [120, 140]}
