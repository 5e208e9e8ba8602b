# Cressing Fen solar farm: two panel arrays, two inverter stations, two pylons; 2-D, flown at 12 m.
# Written for freeform_new8 (an unseen evaluation set). Start at the site cabin, inside the
# maintenance track corridor along the south fence.
name: cressing_fen_solar
origin: {lat: 52.6021, lon: 0.2874, alt: 48.0}
dt: 1.0
workspace: {x: [0, 320], y: [0, 220], z: [0, 60]}
planar_altitude: 12.0
start: {position: [15, 15], velocity: [0, 0]}
vehicle: m300_sim
regions:
  - name: site_cabin
    kind: home
    aliases: [welfare cabin, cabin, home]
    box: {x: [5, 25], y: [5, 25]}
  - name: maintenance_track
    kind: corridor
    aliases: [access track, the track]
    box: {x: [0, 320], y: [0, 30]}
  - name: site_gate
    kind: authorization
    aliases: [main gate, security gate]
    box: {x: [40, 50], y: [5, 25]}
  - name: inverter_station_one
    kind: target
    aliases: [inverter one, inverter 1, first inverter]
    box: {x: [100, 115], y: [8, 22]}
  - name: inverter_station_two
    kind: target
    aliases: [inverter two, inverter 2, second inverter]
    box: {x: [140, 155], y: [118, 132]}
  - name: substation_compound
    kind: goal
    aliases: [substation, grid substation]
    box: {x: [280, 315], y: [5, 28]}
  - name: north_panel_array
    kind: search
    aliases: [north array, north panels]
    box: {x: [60, 220], y: [140, 200]}
  - name: south_panel_array
    kind: search
    aliases: [south array, south panels]
    box: {x: [60, 220], y: [50, 110]}
  - name: weather_station
    kind: waypoint
    aliases: [met station, weather mast]
    box: {x: [20, 30], y: [180, 190]}
  - name: balancing_pond
    kind: goal
    aliases: [drainage pond, the pond]
    box: {x: [250, 300], y: [150, 200]}
  - name: battery_storage_yard
    kind: restricted
    aliases: [battery yard, battery compound]
    box: {x: [230, 270], y: [40, 70]}
  - name: skylark_nesting_area
    kind: no_fly
    aliases: [nesting area, skylark plot, bird reserve]
    box: {x: [0, 40], y: [120, 170]}
  - name: west_pylon
    kind: obstacle
    aliases: [western pylon]
    box: {x: [30, 38], y: [100, 108]}
  - name: east_pylon
    kind: obstacle
    aliases: [eastern pylon]
    box: {x: [290, 298], y: [100, 108]}
