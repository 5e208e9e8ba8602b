# River flood rescue on the Ouse flood plain (evaluation world of freeform_new3, 3-D).
# The levee road runs east along the south edge and holds the incident command post, the
# sandbag depot and the pumping station; everything else lies out on the flooded plain.
name: ouse_flood
origin: {lat: 53.9521, lon: -1.0712, alt: 14.0}
dt: 1.0
workspace: {x: [0, 500], y: [0, 400], z: [0, 120]}
start: {position: [30, 30, 20]}
vehicle: m300_sim
regions:
  - {name: incident_command_post, kind: home, aliases: [command post, icp], box: {x: [10, 50], y: [10, 50]}}
  - {name: levee_road_corridor, kind: corridor, aliases: [levee road], box: {x: [0, 480], y: [5, 70]}}
  - {name: sandbag_depot, kind: goal, box: {x: [200, 230], y: [30, 60]}}
  - {name: pumping_station, kind: target, box: {x: [400, 430], y: [20, 50]}}
  - {name: north_levee_breach, kind: search, box: {x: [120, 170], y: [300, 350]}}
  - {name: south_levee_breach, kind: search, box: {x: [330, 380], y: [110, 160]}}
  - {name: flooded_caravan_park, kind: search, aliases: [caravan park], box: {x: [50, 130], y: [180, 260]}}
  - {name: st_marys_church, kind: target, aliases: [church roof], box: {x: [250, 270], y: [250, 270]}}
  - {name: stranded_minibus, kind: target, box: {x: [420, 440], y: [300, 320]}}
  - {name: river_footbridge, kind: waypoint, aliases: [footbridge], box: {x: [280, 300], y: [150, 170]}}
  - {name: river_gauge_station, kind: waypoint, aliases: [river gauge], box: {x: [460, 480], y: [200, 220]}}
  - {name: rescue_boat_slipway, kind: landing, aliases: [slipway], box: {x: [180, 210], y: [120, 150]}}
  - {name: police_cordon_checkpoint, kind: authorization, aliases: [police cordon], box: {x: [300, 330], y: [75, 100]}}
  - {name: chemical_works_yard, kind: restricted, aliases: [chemical works], box: {x: [400, 480], y: [100, 170]}}
  - {name: air_ambulance_lane, kind: no_fly, box: {x: [200, 240], y: [180, 400]}}
  - {name: gas_main_leak, kind: no_fly, box: {x: [300, 340], y: [300, 340]}}
  - {name: collapsed_pylon, kind: obstacle, box: {x: [150, 170], y: [150, 170]}}
  - {name: flood_area_boundary, kind: geofence, box: {x: [0, 500], y: [0, 400]}}
