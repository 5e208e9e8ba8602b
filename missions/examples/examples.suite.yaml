# The example missions in wind, five seeds each (docs/regress.md):
#   skyspec regress missions/examples/examples.suite.yaml --workers 2 --junit build/examples.xml --out build/examples
name: examples
missions:
  - mission: sar.mission.yaml
  - mission: task1.mission.yaml
  - mission: task2.mission.yaml
  - mission: task3.mission.yaml
    repair: auto                  # infeasible as written (paper Task 3): flown as repaired
  - name: sar3
    world: sar3.world.yaml
    stl: "F[0:60](T1) & F[0:60](T2) & F[0:60](T3) & G[0:60](~NFZ1) & G[0:60](~NFZ2) & G[0:60](~NFZ3) & G[0:60](~NFZ4) & G[0:60](~NFZ5)"
grid:
  wind:                           # from: the compass direction the wind blows from, degrees
    - {speed: 0}
    - {speed: 3, from: 270}
    - {speed: 3, from: 0}
    - {speed: 5, from: 225}
  turbulence: 1                   # MIL-F-8785C severity
  gps_noise: 0.3                  # m, 1-sigma horizontal
runs: 5
seed: 1
pass:
  verdict: PASS                   # every counted run keeps the STL (robustness >= 0, no keep-out breach)
  min_margin: 0.0                 # m
  pass_fraction: 1.0
