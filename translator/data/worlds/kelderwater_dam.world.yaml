# Dam and reservoir inspection (3-D): spillway gates, intake tower and downstream works for the evalset5 free-form set.
name: kelderwater_dam
description: Concrete gravity dam; the reservoir lies north of the wall, the stilling basin south; access road along the west side.
origin: {lat: 56.4312, lon: -4.2875, alt: 210.0}
dt: 1.0
workspace: {x: [0, 400], y: [0, 200], z: [0, 120]}
start: {position: [20, 20, 30], velocity: [0, 0, 0]}
vehicle: m300_sim
regions:
  - name: control_room
    kind: home
    aliases: [control room, home, base, the control building]
    box: {x: [10, 30], y: [10, 30]}
  - name: west_access_road
    kind: corridor
    aliases: [west access road, access road, the access track]
    box: {x: [0, 60], y: [0, 200]}
  - name: valve_house
    kind: target
    aliases: [valve house, valve building]
    box: {x: [30, 50], y: [60, 80]}
  - name: spillway_gate_one
    kind: target
    aliases: [spillway gate 1, gate one, gate 1, first spillway gate]
    box: {x: [180, 200], y: [95, 105], z: [20, 50]}
  - name: spillway_gate_two
    kind: target
    aliases: [spillway gate 2, gate two, gate 2, second spillway gate]
    box: {x: [220, 240], y: [95, 105], z: [20, 50]}
  - name: intake_tower
    kind: target
    aliases: [intake tower, draw-off tower, the intake]
    box: {x: [120, 135], y: [140, 155]}
  - name: dam_crest_road
    kind: search
    aliases: [dam crest road, crest road, dam crest, top of the dam]
    box: {x: [80, 340], y: [100, 110]}
  - name: stilling_basin
    kind: search
    aliases: [stilling basin, plunge pool]
    box: {x: [170, 260], y: [40, 80]}
  - name: north_shoreline
    kind: search
    aliases: [north shoreline, north shore, far shore]
    box: {x: [100, 380], y: [180, 200]}
  - name: fish_pass
    kind: search
    aliases: [fish pass, fish ladder]
    box: {x: [300, 320], y: [20, 95]}
  - name: left_abutment
    kind: waypoint
    aliases: [left abutment, west abutment]
    box: {x: [40, 60], y: [100, 120]}
  - name: right_abutment
    kind: waypoint
    aliases: [right abutment, east abutment]
    box: {x: [350, 370], y: [100, 120]}
  - name: dam_safety_checkpoint
    kind: authorization
    aliases: [dam safety checkpoint, safety checkpoint, reservoir safety officer]
    box: {x: [20, 40], y: [120, 135]}
  - name: boat_jetty
    kind: landing
    aliases: [boat jetty, jetty, the landing stage]
    box: {x: [70, 90], y: [150, 165]}
  - name: hydro_substation
    kind: no_fly
    aliases: [hydro substation, substation, switchyard]
    box: {x: [100, 150], y: [10, 50]}
  - name: east_pylon
    kind: obstacle
    aliases: [east pylon, eastern pylon]
    box: {x: [280, 290], y: [40, 50], z: [0, 70]}
  - name: west_pylon
    kind: obstacle
    aliases: [west pylon, western pylon]
    box: {x: [75, 85], y: [60, 70], z: [0, 70]}
