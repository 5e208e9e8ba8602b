# University campus survey and inspection (evaluation world of freeform_new3, 3-D).
# The main avenue runs north from the estates drone pad past the war memorial to the north
# gate; the clock tower's belfry is a band from 30 m to 60 m.
name: fenwick_campus
origin: {lat: 52.2043, lon: 0.1149, alt: 12.0}
dt: 1.0
workspace: {x: [0, 400], y: [0, 400], z: [0, 100]}
start: {position: [200, 20, 15]}
vehicle: m300_sim
regions:
  - {name: estates_drone_pad, kind: home, aliases: [drone pad], box: {x: [180, 220], y: [0, 40]}}
  - {name: main_avenue_corridor, kind: corridor, aliases: [main avenue], box: {x: [180, 220], y: [0, 400]}}
  - {name: war_memorial, kind: waypoint, box: {x: [190, 210], y: [150, 170]}}
  - {name: north_gate, kind: waypoint, box: {x: [185, 215], y: [370, 395]}}
  - {name: clock_tower, kind: target, box: {x: [100, 120], y: [200, 220], z: [30, 60]}}
  - {name: water_tower, kind: target, box: {x: [320, 340], y: [300, 320]}}
  - {name: library_roof_terrace, kind: landing, aliases: [library roof], box: {x: [130, 175], y: [250, 280]}}
  - {name: north_car_park, kind: search, box: {x: [40, 120], y: [320, 380]}}
  - {name: south_car_park, kind: search, box: {x: [260, 340], y: [40, 100]}}
  - {name: botanic_greenhouses, kind: search, aliases: [greenhouses], box: {x: [20, 80], y: [80, 140]}}
  - {name: student_union_plaza, kind: goal, aliases: [union plaza], box: {x: [230, 270], y: [180, 220]}}
  - {name: security_lodge, kind: authorization, box: {x: [240, 260], y: [130, 150]}}
  - {name: chemistry_lab_compound, kind: restricted, aliases: [chemistry compound], box: {x: [300, 380], y: [150, 230]}}
  - {name: childrens_nursery, kind: no_fly, aliases: [nursery], box: {x: [30, 90], y: [200, 260]}}
  - {name: hospital_helipad, kind: no_fly, box: {x: [330, 390], y: [340, 390]}}
  - {name: new_build_crane, kind: obstacle, aliases: [tower crane], box: {x: [260, 280], y: [260, 280]}}
  - {name: campus_boundary, kind: geofence, box: {x: [0, 400], y: [0, 400]}}
