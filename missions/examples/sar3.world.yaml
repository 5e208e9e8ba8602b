# The `sar3` instance of shared/benchmarks/planning.md: three targets, five no-fly zones.
name: sar3
origin: {lat: 22.5886, lon: 113.9706, alt: 30.0}   # HITSZ campus, Shenzhen
dt: 1.0
workspace: {x: [0, 100], y: [0, 100], z: [0, 50]}
planar_altitude: 10.0
start: {position: [5, 5], velocity: [0, 0]}
vehicle: m300_sim
regions:
  - {name: T1, kind: target, box: {x: [85, 91], y: [40, 46]}}
  - {name: T2, kind: target, box: {x: [10, 16], y: [85, 91]}}
  - {name: T3, kind: target, box: {x: [50, 56], y: [85, 91]}}
  - {name: NFZ1, kind: no_fly, box: {x: [20, 35], y: [10, 40]}}
  - {name: NFZ2, kind: no_fly, box: {x: [45, 60], y: [30, 55]}}
  - {name: NFZ3, kind: no_fly, box: {x: [70, 85], y: [5, 25]}}
  - {name: NFZ4, kind: no_fly, box: {x: [25, 45], y: [60, 80]}}
  - {name: NFZ5, kind: no_fly, box: {x: [65, 80], y: [65, 90]}}
