# A 3-D offshore wind farm world for an independent free-form evaluation set: two turbine
# rows to survey, a substation and met mast to inspect, a permit checkpoint, a transit lane,
# a helicopter exclusion zone and a crane barge; dt = 1.0 s.
name: brightwater_wind
origin: {lat: 54.1200, lon: 1.8800, alt: 0.0}
dt: 1.0
workspace: {x: [0, 200], y: [0, 200], z: [0, 60]}
start: {position: [8, 8, 15]}
vehicle: m300_sim
regions:
  - {name: service_platform, kind: home, aliases: [the platform, home pad], box: {x: [0, 15], y: [0, 15]}}
  - {name: north_turbine_row, kind: search, aliases: [north row, northern turbines], box: {x: [40, 160], y: [150, 170]}}
  - {name: south_turbine_row, kind: search, aliases: [south row, southern turbines], box: {x: [40, 160], y: [60, 80]}}
  - {name: substation_deck, kind: target, aliases: [the substation, offshore substation], box: {x: [95, 110], y: [105, 120]}}
  - {name: met_mast, kind: waypoint, aliases: [weather mast], box: {x: [170, 178], y: [110, 118]}}
  - {name: cable_buoy, kind: goal, aliases: [export cable buoy], box: {x: [20, 28], y: [120, 128]}}
  - {name: crew_vessel_deck, kind: landing, aliases: [crew boat, vessel deck], box: {x: [60, 72], y: [20, 32]}}
  - {name: permit_checkpoint, kind: authorization, aliases: [clearance point], box: {x: [80, 88], y: [90, 98]}}
  - {name: transit_lane, kind: corridor, aliases: [the lane, access lane], box: {x: [0, 200], y: [0, 130]}}
  - {name: helicopter_exclusion, kind: no_fly, aliases: [helicopter exclusion zone, heli zone, helideck exclusion], box: {x: [130, 160], y: [10, 40]}}
  - {name: crane_barge, kind: obstacle, aliases: [the barge], box: {x: [120, 130], y: [95, 105], z: [0, 40]}}
  - {name: farm_boundary, kind: geofence, aliases: [], box: {x: [0, 200], y: [0, 200]}}
