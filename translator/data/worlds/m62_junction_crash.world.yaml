# Motorway incident at a junction: the hard shoulder is the way in, a crash and a debris field
# across the carriageway, two slip roads; flown flat at 20 m (2-D).
name: m62_junction_crash
origin: {lat: 53.6712, lon: -1.8435, alt: 190.0}
dt: 1.0
workspace: {x: [0, 300], y: [0, 80], z: [0, 60]}
planar_altitude: 20.0
start: {position: [5, 6], velocity: [0, 0]}
vehicle: m300_sim
regions:
  - {name: hard_shoulder, kind: corridor, box: {x: [0, 300], y: [0, 14]}}
  - {name: service_area_car_park, kind: home, box: {x: [0, 12], y: [0, 12]}}
  - {name: police_checkpoint, kind: authorization, box: {x: [100, 110], y: [2, 12]}}
  - {name: rendezvous_point, kind: goal, box: {x: [140, 150], y: [2, 12]}}
  - {name: overturned_lorry, kind: target, box: {x: [250, 262], y: [2, 12]}}
  - {name: crash_scene, kind: target, box: {x: [200, 220], y: [20, 40]}}
  - {name: debris_field, kind: search, box: {x: [230, 280], y: [20, 45]}}
  - {name: northbound_tailback, kind: search, box: {x: [20, 150], y: [48, 60]}}
  - {name: east_slip_road, kind: waypoint, box: {x: [270, 290], y: [62, 74]}}
  - {name: west_slip_road, kind: waypoint, box: {x: [20, 40], y: [62, 74]}}
  - {name: air_ambulance_landing_site, kind: no_fly, box: {x: [160, 190], y: [60, 80]}}
  - {name: overhead_sign_gantry, kind: obstacle, box: {x: [120, 124], y: [16, 46]}}
  - {name: bridge_pier, kind: obstacle, box: {x: [60, 66], y: [30, 36]}}
