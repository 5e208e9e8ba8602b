# The paper's search-and-rescue setting (Sec. VI-C): three rescue areas, five no-fly zones,
# in a 100 m x 100 m workspace flown at a fixed 10 m altitude.
name: sar
origin: {lat: 22.5886, lon: 113.9706, alt: 30.0}
dt: 1.0
workspace: {x: [0, 100], y: [0, 100], z: [0, 50]}
planar_altitude: 10.0
start: {position: [5, 5], velocity: [0, 0]}
vehicle: m300_sim
regions:
  - name: R_s1
    kind: search
    aliases: [rescue area 1, search area 1, area 1]
    box: {x: [85, 91], y: [40, 46]}
  - name: R_s2
    kind: search
    aliases: [rescue area 2, search area 2, area 2]
    box: {x: [10, 16], y: [85, 91]}
  - name: R_s3
    kind: search
    aliases: [rescue area 3, search area 3, area 3]
    box: {x: [50, 56], y: [85, 91]}
  - {name: R_nf1, kind: no_fly, aliases: [no-fly zone 1], box: {x: [20, 35], y: [10, 40]}}
  - {name: R_nf2, kind: no_fly, aliases: [no-fly zone 2], box: {x: [45, 60], y: [30, 55]}}
  - {name: R_nf3, kind: no_fly, aliases: [no-fly zone 3], box: {x: [70, 85], y: [5, 25]}}
  - {name: R_nf4, kind: no_fly, aliases: [no-fly zone 4], box: {x: [25, 45], y: [60, 80]}}
  - {name: R_nf5, kind: no_fly, aliases: [no-fly zone 5], box: {x: [65, 80], y: [65, 90]}}
  - {name: H, kind: home, aliases: [home, launch point], box: {x: [0, 10], y: [0, 10]}}
