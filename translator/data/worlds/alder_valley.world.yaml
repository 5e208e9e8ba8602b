# Evaluation-only world (freeform_new): a mountain valley for search and rescue. Base camp at the
# valley mouth, three search sectors, a refuge hut and a footbridge, a saddle waypoint, a meadow
# landing zone, a ranger station that clears entry, the valley-floor corridor, a nesting cliff
# no-fly zone and a power line crossing the valley; dt = 1.0 s.
# The aircraft starts airborne over home at transit altitude, so altitude floors and the corridor hold from t = 0.
name: alder_valley
origin: {lat: 46.5310, lon: 8.1120, alt: 1450.0}
dt: 1.0
workspace: {x: [0, 400], y: [0, 400], z: [0, 150]}
start: {position: [170, 10, 50]}
vehicle: m300_sim
regions:
  - {name: base_camp, kind: home, aliases: [camp, home, home base], box: {x: [160, 180], y: [0, 20]}}
  - {name: S_north_gully, kind: search, aliases: [north gully, the gully, search area 1], box: {x: [120, 200], y: [300, 380]}}
  - {name: S_scree_slope, kind: search, aliases: [scree slope, scree field, search area 2], box: {x: [260, 340], y: [200, 280]}}
  - {name: S_lake_shore, kind: search, aliases: [lake shore, lakeshore, search area 3], box: {x: [40, 120], y: [180, 240]}}
  - {name: T_mountain_hut, kind: target, aliases: [mountain hut, refuge hut, the hut], box: {x: [300, 315], y: [340, 355]}}
  - {name: T_footbridge, kind: target, aliases: [footbridge, rope bridge, the bridge], box: {x: [180, 190], y: [120, 130]}}
  - {name: WP_saddle, kind: waypoint, aliases: [the saddle, saddle, the col], box: {x: [220, 240], y: [380, 400]}}
  - {name: LZ_meadow, kind: landing, aliases: [meadow, the meadow, landing zone, meadow LZ], box: {x: [60, 90], y: [60, 90]}}
  - {name: A_ranger_station, kind: authorization, aliases: [ranger station, ranger post, the rangers], box: {x: [150, 165], y: [40, 55]}}
  - {name: C_valley_floor, kind: corridor, aliases: [valley floor, valley corridor, the valley floor corridor], box: {x: [150, 230], y: [0, 400]}}
  - {name: NFZ_eagle_cliff, kind: no_fly, aliases: [eagle cliff, nesting cliff, the nest site], box: {x: [340, 400], y: [80, 160]}}
  - {name: O_power_line, kind: obstacle, aliases: [power line, the powerline, pylons], box: {x: [0, 400], y: [160, 166], z: [0, 35]}}
