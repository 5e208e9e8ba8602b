# Ski resort, missing-skier search: a main piste up the west side, the upper bowl and a gully,
# a chairlift pylon line that can be overflown above 60 m (3-D).
name: glen_corrie_ski
origin: {lat: 57.1326, lon: -3.6419, alt: 640.0}
dt: 1.0
workspace: {x: [0, 250], y: [0, 250], z: [0, 150]}
start: {position: [20, 20, 40], velocity: [0, 0, 0]}
vehicle: m300_sim
regions:
  - {name: main_piste, kind: corridor, box: {x: [0, 60], y: [0, 250]}}
  - {name: base_lodge, kind: home, box: {x: [10, 30], y: [10, 30]}}
  - {name: ski_patrol_hut, kind: authorization, box: {x: [30, 45], y: [120, 135]}}
  - {name: summit_station, kind: landing, box: {x: [20, 40], y: [225, 245]}}
  - {name: upper_bowl, kind: search, box: {x: [100, 200], y: [180, 240]}}
  - {name: black_run_gully, kind: search, box: {x: [180, 230], y: [60, 140]}}
  - {name: last_seen_point, kind: target, box: {x: [140, 150], y: [150, 160]}}
  - {name: north_snowcat_shed, kind: target, box: {x: [90, 100], y: [100, 110]}}
  - {name: south_snowcat_shed, kind: target, box: {x: [90, 100], y: [20, 30]}}
  - {name: chairlift_top, kind: waypoint, box: {x: [200, 210], y: [160, 170]}}
  - {name: rescue_sled_drop, kind: goal, box: {x: [120, 130], y: [120, 130]}}
  - {name: avalanche_control_zone, kind: no_fly, box: {x: [100, 170], y: [60, 90]}}
  - {name: lift_pylons, kind: obstacle, box: {x: [70, 76], y: [40, 200], z: [0, 60]}}
  - {name: resort_boundary, kind: geofence, box: {x: [0, 250], y: [0, 250], z: [0, 150]}}
