# A 3-D campus world for the translator's free-form test set: every task kind, two no-fly
# zones and an obstacle, dt = 0.5 s (so "60 s" is 120 steps).
name: campus
origin: {lat: 22.5886, lon: 113.9706, alt: 30.0}
dt: 0.5
workspace: {x: [0, 200], y: [0, 200], z: [0, 120]}
start: {position: [5, 5, 0]}
vehicle: m300_sim
regions:
  - {name: helipad, kind: home, aliases: [home, launch pad, base], box: {x: [0, 10], y: [0, 10]}}
  - {name: north tower, kind: target, aliases: [tower N], box: {x: [90, 100], y: [180, 190]}}
  - {name: water tank, kind: target, box: {x: [150, 160], y: [120, 130]}}
  - {name: library roof, kind: target, aliases: [library], box: {x: [40, 55], y: [100, 115]}}
  - {name: parking lot B, kind: search, aliases: [lot B], box: {x: [120, 150], y: [20, 45]}}
  - {name: sports field, kind: search, aliases: [field], box: {x: [20, 60], y: [150, 190]}}
  - {name: checkpoint alpha, kind: authorization, aliases: [gate alpha], box: {x: [100, 105], y: [60, 65]}}
  - {name: lab zone, kind: restricted, aliases: [laboratory zone], box: {x: [160, 190], y: [60, 90]}}
  - {name: east corridor, kind: corridor, box: {x: [0, 200], y: [40, 80]}}
  - {name: NFZ1, kind: no_fly, aliases: [no-fly zone 1], box: {x: [60, 80], y: [20, 40]}}
  - {name: NFZ2, kind: no_fly, aliases: [no-fly zone 2], box: {x: [110, 130], y: [140, 170]}}
  - {name: crane, kind: obstacle, aliases: [construction crane], box: {x: [70, 75], y: [120, 125]}}
  - {name: landing pad 2, kind: landing, box: {x: [185, 195], y: [185, 195]}}
