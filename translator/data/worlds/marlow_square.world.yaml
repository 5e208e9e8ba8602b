# Evaluation-only world (freeform_new): a town centre incident. The fire station is home; the
# clock tower, town hall and market hall to inspect, a fountain waypoint, the riverside park to
# search, a police cordon point that clears entry to the burning warehouse, the high street
# corridor, the school and the hospital as no-fly zones and the church spire obstacle; dt = 1.0 s.
# The aircraft starts airborne over home at transit altitude, so altitude floors and the corridor hold from t = 0.
name: marlow_square
origin: {lat: 51.5710, lon: -0.7770, alt: 35.0}
dt: 1.0
workspace: {x: [0, 250], y: [0, 250], z: [0, 100]}
start: {position: [115, 10, 75]}
vehicle: m300_sim
regions:
  - {name: fire_station, kind: home, aliases: [the station, home], box: {x: [105, 125], y: [0, 20]}}
  - {name: T_clock_tower, kind: target, aliases: [clock tower, the clock], box: {x: [120, 128], y: [120, 128]}}
  - {name: T_town_hall, kind: target, aliases: [town hall, council offices], box: {x: [90, 115], y: [140, 165]}}
  - {name: T_market_hall, kind: target, aliases: [market hall, covered market, the market], box: {x: [140, 170], y: [90, 110]}}
  - {name: WP_fountain, kind: waypoint, aliases: [fountain, the fountain], box: {x: [125, 135], y: [100, 110]}}
  - {name: S_riverside_park, kind: search, aliases: [riverside park, the park, river park], box: {x: [20, 120], y: [200, 245]}}
  - {name: A_police_cordon, kind: authorization, aliases: [police cordon, cordon point, police checkpoint], box: {x: [200, 210], y: [150, 160]}}
  - {name: G_burning_warehouse, kind: goal, aliases: [burning warehouse, the warehouse, warehouse fire], box: {x: [210, 245], y: [170, 210]}}
  - {name: C_high_street, kind: corridor, aliases: [high street, main street, the high street corridor], box: {x: [95, 145], y: [0, 250]}}
  - {name: NFZ_school, kind: no_fly, aliases: [school, the school, st marys school], box: {x: [30, 70], y: [80, 130]}}
  - {name: NFZ_hospital, kind: no_fly, aliases: [hospital, the hospital, hospital helipad], box: {x: [170, 240], y: [220, 250]}}
  - {name: O_church_spire, kind: obstacle, aliases: [church spire, the spire, steeple], box: {x: [150, 156], y: [150, 156], z: [0, 60]}}
