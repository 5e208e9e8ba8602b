# Thornbury motor racing circuit on race day: marshalling and incident flights from race
# control (planar, flown at 25 m, the paper's simulation limits). Written for freeform_new7.
name: thornbury_circuit
description: Motor racing circuit, race-day support flights from race control.
origin: {lat: 52.0714, lon: -1.0168, alt: 150.0}
dt: 1.0
workspace: {x: [0, 320], y: [0, 220], z: [0, 60]}
planar_altitude: 25.0
start: {position: [30, 20], velocity: [0, 0]}
vehicle: m300_sim
regions:
  - name: race_control
    kind: home
    aliases: [race control, home, base]
    box: {x: [20, 40], y: [10, 30]}
  - name: pit_lane
    kind: corridor
    aliases: [pit lane, pits, pit road]
    box: {x: [10, 210], y: [8, 32]}
  - name: medical_centre
    kind: landing
    aliases: [medical centre, medical center, med centre]
    box: {x: [100, 120], y: [10, 30]}
  - name: pit_exit
    kind: waypoint
    aliases: [pit exit, end of the pit lane, pit lane exit]
    box: {x: [185, 205], y: [10, 30]}
  - name: marshals_post
    kind: authorization
    aliases: [marshals post, marshal post, post twelve, post 12]
    box: {x: [230, 245], y: [30, 45]}
  - name: turn_one_gravel_trap
    kind: search
    aliases: [turn one gravel trap, turn 1 gravel trap, gravel trap, turn one run-off]
    box: {x: [270, 305], y: [55, 100]}
  - name: main_grandstand
    kind: search
    aliases: [main grandstand, main stand]
    box: {x: [60, 160], y: [40, 60]}
  - name: hairpin_grandstand
    kind: search
    aliases: [hairpin grandstand, hairpin stand]
    box: {x: [215, 250], y: [185, 210]}
  - name: hairpin_bend
    kind: target
    aliases: [hairpin bend, the hairpin, hairpin, turn four, turn 4]
    box: {x: [255, 285], y: [150, 180]}
  - name: chicane
    kind: waypoint
    aliases: [the chicane, turn nine, turn 9]
    box: {x: [140, 170], y: [160, 185]}
  - name: parc_ferme
    kind: goal
    aliases: [parc ferme, scrutineering bay, scrutineering]
    box: {x: [30, 65], y: [150, 180]}
  - name: spectator_bank
    kind: no_fly
    aliases: [spectator bank, spectator banking, the crowd]
    box: {x: [190, 250], y: [95, 125]}
  - name: paddock_campsite
    kind: no_fly
    aliases: [paddock campsite, campsite, camping field]
    box: {x: [20, 90], y: [80, 130]}
  - name: tv_gantry
    kind: obstacle
    aliases: [tv gantry, camera gantry]
    box: {x: [120, 135], y: [95, 110]}
