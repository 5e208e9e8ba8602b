# Penhallow Head: a coastline and cliff rescue below a lighthouse, 3-D (sea level at z = 0,
# cliff top near 45 m). Written for freeform_new8 (an unseen evaluation set). Start in the
# clifftop car park at 50 m, inside the coast path corridor.
name: penhallow_head_cliffs
origin: {lat: 50.0414, lon: -5.2519, alt: 53.0}
dt: 1.0
workspace: {x: [0, 400], y: [0, 300], z: [0, 120]}
start: {position: [30, 250, 50], velocity: [0, 0, 0]}
vehicle: m300_sim
regions:
  - name: clifftop_car_park
    kind: home
    aliases: [car park, home, the van]
    box: {x: [10, 50], y: [240, 280], z: [45, 80]}
  - name: coast_path
    kind: corridor
    aliases: [cliff path, coastal footpath]
    box: {x: [0, 400], y: [230, 270], z: [40, 100]}
  - name: lookout_hut
    kind: waypoint
    aliases: [coastguard lookout, lookout]
    box: {x: [150, 165], y: [235, 250], z: [45, 60]}
  - name: cordon_post
    kind: authorization
    aliases: [coastguard cordon, checkpoint, cordon]
    box: {x: [300, 315], y: [235, 250], z: [40, 55]}
  - name: rockfall_zone
    kind: restricted
    aliases: [rockfall area, rock fall]
    box: {x: [320, 380], y: [150, 200], z: [0, 60]}
  - name: cove_beach
    kind: search
    aliases: [the cove, cove, beach]
    box: {x: [80, 140], y: [120, 150], z: [0, 15]}
  - name: sea_cave_mouth
    kind: target
    aliases: [cave mouth, the cave, sea cave]
    box: {x: [160, 175], y: [130, 145], z: [0, 10]}
  - name: upper_ledge
    kind: search
    aliases: [top ledge, high ledge]
    box: {x: [100, 140], y: [150, 160], z: [25, 35]}
  - name: lower_ledge
    kind: search
    aliases: [bottom ledge, low ledge]
    box: {x: [100, 140], y: [150, 160], z: [8, 18]}
  - name: lifeboat_rendezvous
    kind: goal
    aliases: [lifeboat, rendezvous point, RV point]
    box: {x: [120, 160], y: [40, 80], z: [0, 20]}
  - name: mackerel_rocks
    kind: target
    aliases: [the rocks, mackerel rock]
    box: {x: [300, 330], y: [60, 90], z: [0, 15]}
  - name: lifeboat_slipway
    kind: landing
    aliases: [slipway, the slip]
    box: {x: [60, 80], y: [150, 170], z: [0, 10]}
  - name: seabird_colony
    kind: no_fly
    aliases: [bird colony, kittiwake ledges]
    box: {x: [240, 300], y: [120, 160], z: [0, 70]}
  - name: rescue_helicopter_lane
    kind: no_fly
    aliases: [helicopter lane, helo lane]
    box: {x: [0, 60], y: [0, 140], z: [30, 120]}
  - name: lighthouse
    kind: obstacle
    aliases: [light tower, the light]
    box: {x: [200, 215], y: [160, 175], z: [0, 85]}
