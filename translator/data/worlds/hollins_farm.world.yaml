# Evaluation-only world (freeform_new): a farm survey. The farmhouse yard is home; three fields
# to sweep, a water tower and a duck pond to check, an old windmill waypoint, a barn landing pad,
# the farm track corridor, the neighbours' house and the cattle pens as no-fly zones and a radio
# mast obstacle; dt = 2.0 s (STL bounds are seconds / 2).
# The aircraft starts airborne over home at transit altitude, so altitude floors and the corridor hold from t = 0.
name: hollins_farm
origin: {lat: 52.1870, lon: -1.7060, alt: 95.0}
dt: 2.0
workspace: {x: [0, 500], y: [0, 500], z: [0, 130]}
start: {position: [65, 20, 45]}
vehicle: m300_sim
regions:
  - {name: farmhouse_yard, kind: home, aliases: [farmhouse, the yard, farmyard, home], box: {x: [45, 85], y: [0, 40]}}
  - {name: S_barley_field, kind: search, aliases: [barley field, the barley, top field], box: {x: [80, 250], y: [300, 450]}}
  - {name: S_orchard, kind: search, aliases: [orchard, the orchard, apple orchard], box: {x: [300, 420], y: [300, 400]}}
  - {name: S_south_pasture, kind: search, aliases: [south pasture, lower pasture, bottom field], box: {x: [250, 450], y: [40, 160]}}
  - {name: T_water_tower, kind: target, aliases: [water tower, the tank tower], box: {x: [200, 210], y: [200, 210]}}
  - {name: T_duck_pond, kind: target, aliases: [duck pond, the pond, stock pond], box: {x: [400, 440], y: [200, 240]}}
  - {name: WP_windmill, kind: waypoint, aliases: [windmill, old windmill, the mill], box: {x: [470, 490], y: [470, 490]}}
  - {name: LZ_barn_pad, kind: landing, aliases: [barn pad, barn landing pad, the pad], box: {x: [50, 60], y: [50, 60]}}
  - {name: C_farm_track, kind: corridor, aliases: [farm track, the track, farm lane], box: {x: [40, 90], y: [0, 500]}}
  - {name: NFZ_neighbours_house, kind: no_fly, aliases: [neighbours house, neighbours' house, the neighbours], box: {x: [150, 200], y: [0, 40]}}
  - {name: NFZ_cattle_pens, kind: no_fly, aliases: [cattle pens, the pens, livestock pens], box: {x: [100, 160], y: [200, 260]}}
  - {name: O_radio_mast, kind: obstacle, aliases: [radio mast, the mast], box: {x: [300, 306], y: [250, 256], z: [0, 90]}}
