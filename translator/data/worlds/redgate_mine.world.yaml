# A 3-D open-pit mine world for an independent free-form evaluation set: pit floor and
# tailings dam to survey, a crusher and ore stockpile to inspect, a gatehouse before the
# drill bench, a haul road corridor, a blast zone and a conveyor gantry; dt = 1.0 s.
name: redgate_mine
origin: {lat: -23.3600, lon: 119.7300, alt: 600.0}
dt: 1.0
workspace: {x: [0, 300], y: [0, 300], z: [0, 80]}
start: {position: [10, 10, 20]}
vehicle: m300_sim
regions:
  - {name: site_office, kind: home, aliases: [the office, home base], box: {x: [0, 20], y: [0, 20]}}
  - {name: pit_floor, kind: search, aliases: [the pit, main pit], box: {x: [120, 200], y: [120, 200]}}
  - {name: tailings_dam, kind: search, aliases: [the tailings, tailings pond], box: {x: [230, 290], y: [30, 90]}}
  - {name: crusher_plant, kind: target, aliases: [the crusher, primary crusher], box: {x: [60, 80], y: [200, 220]}}
  - {name: ore_stockpile, kind: target, aliases: [the stockpile, ROM pad], box: {x: [90, 115], y: [40, 60]}}
  - {name: survey_marker, kind: waypoint, aliases: [trig point, benchmark], box: {x: [40, 46], y: [120, 126]}}
  - {name: drill_bench, kind: goal, aliases: [bench five, drilling bench], box: {x: [210, 240], y: [220, 250]}}
  - {name: gatehouse, kind: authorization, aliases: [gate house, security gate, the gate], box: {x: [150, 158], y: [60, 68]}}
  - {name: haul_road, kind: corridor, aliases: [main haul road, the road], box: {x: [0, 300], y: [0, 100]}}
  - {name: workshop_helipad, kind: landing, aliases: [helipad, the pad], box: {x: [25, 35], y: [60, 70]}}
  - {name: blast_zone, kind: no_fly, aliases: [blast area, shot zone], box: {x: [200, 260], y: [130, 180]}}
  - {name: conveyor_gantry, kind: obstacle, aliases: [the conveyor, overland conveyor], box: {x: [60, 70], y: [90, 160], z: [0, 35]}}
