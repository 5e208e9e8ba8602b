# Airport perimeter patrol (3-D). The active runway runs east-west through the middle; the
# perimeter road along the south fence is the corridor the drone launches in. Two hangars stand
# side by side north of the runway. Written for the freeform_new6 evaluation set.
name: fenwick_airfield
origin: {lat: 51.2760, lon: -0.7770, alt: 70.0}
dt: 1.0
workspace: {x: [0, 400], y: [0, 200], z: [0, 100]}
start: {position: [20, 20, 30], velocity: [0, 0, 0]}
vehicle: m300_sim
regions:
  - name: crash_fire_station
    kind: home
    aliases: [fire station, base]
    box: {x: [5, 35], y: [5, 35], z: [0, 40]}
  - name: perimeter_road
    kind: corridor
    box: {x: [0, 400], y: [0, 40], z: [10, 50]}
  - name: south_perimeter_fence
    kind: search
    aliases: [south fence]
    box: {x: [40, 320], y: [2, 12], z: [10, 25]}
  - name: north_perimeter_fence
    kind: search
    aliases: [north fence]
    box: {x: [40, 360], y: [185, 198], z: [5, 25]}
  - name: east_perimeter_fence
    kind: search
    aliases: [east fence]
    box: {x: [388, 398], y: [20, 180], z: [5, 25]}
  - name: cargo_apron
    kind: goal
    box: {x: [240, 280], y: [15, 35], z: [10, 30]}
  - name: hangar_one
    kind: waypoint
    aliases: [hangar 1]
    box: {x: [60, 90], y: [150, 175], z: [15, 35]}
  - name: hangar_two
    kind: waypoint
    aliases: [hangar 2]
    box: {x: [100, 130], y: [150, 175], z: [15, 35]}
  - name: radar_dome
    kind: target
    aliases: [radar]
    box: {x: [300, 320], y: [140, 160], z: [15, 40]}
  - name: ils_localizer
    kind: target
    aliases: [localizer]
    box: {x: [370, 385], y: [92, 108], z: [3, 15]}
  - name: airside_ops_checkpoint
    kind: authorization
    aliases: [ops checkpoint]
    box: {x: [40, 55], y: [45, 60], z: [0, 30]}
  - name: taxiway_bravo
    kind: restricted
    aliases: [taxiway B]
    box: {x: [200, 300], y: [120, 135], z: [0, 40]}
  - name: apron_helipad
    kind: landing
    aliases: [helipad]
    box: {x: [150, 165], y: [50, 65], z: [0, 10]}
  - name: active_runway
    kind: no_fly
    aliases: [runway]
    box: {x: [50, 350], y: [90, 110]}
  - name: control_tower
    kind: obstacle
    box: {x: [180, 195], y: [150, 165], z: [0, 45]}
  - name: fuel_farm
    kind: no_fly
    box: {x: [330, 370], y: [10, 45]}
