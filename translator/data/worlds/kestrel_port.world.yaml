# Evaluation-only world (freeform_new): an industrial port. Ops pad at the west end of the quay, a
# ship-to-shore crane, a tanker berth and a flare stack to inspect, the container
# stacks to search, a lighthouse waypoint, a security gate in front of the bonded warehouse,
# the quay lane corridor, the port boundary geofence, a chemical plant no-fly zone and a
# gantry obstacle; dt = 1.0 s.
# The aircraft starts airborne over home at transit altitude, so altitude floors and the corridor hold from t = 0.
name: kestrel_port
origin: {lat: 53.5480, lon: 9.9620, alt: 8.0}
dt: 1.0
workspace: {x: [0, 320], y: [0, 320], z: [0, 80]}
start: {position: [6, 250, 40]}
vehicle: m300_sim
regions:
  - {name: ops_pad, kind: home, aliases: [operations pad, launch pad, home], box: {x: [0, 12], y: [244, 256]}}
  - {name: T_crane_4, kind: target, aliases: [crane 4, crane four, STS crane], box: {x: [200, 210], y: [250, 260]}}
  - {name: T_tanker_berth, kind: target, aliases: [tanker berth, berth 7, berth seven], box: {x: [250, 290], y: [150, 170]}}
  - {name: T_flare_stack, kind: target, aliases: [flare stack, the flare], box: {x: [120, 126], y: [60, 66]}}
  - {name: S_container_stacks, kind: search, aliases: [container stacks, the stacks, box stacks], box: {x: [140, 230], y: [100, 200]}}
  - {name: WP_lighthouse, kind: waypoint, aliases: [lighthouse, the lighthouse, breakwater light], box: {x: [285, 295], y: [285, 295]}}
  - {name: A_security_gate, kind: authorization, aliases: [security gate, the checkpoint, gate 2, gate two], box: {x: [100, 110], y: [20, 30]}}
  - {name: G_bonded_warehouse, kind: goal, aliases: [bonded warehouse, the warehouse], box: {x: [160, 200], y: [20, 50]}}
  - {name: C_quay_lane, kind: corridor, aliases: [quay lane, quay corridor, the quay], box: {x: [0, 300], y: [240, 300]}}
  - {name: GF_port_boundary, kind: geofence, aliases: [port boundary, the port fence, port perimeter], box: {x: [0, 300], y: [0, 300]}}
  - {name: NFZ_chem_plant, kind: no_fly, aliases: [chemical plant, chem plant, the refinery], box: {x: [20, 90], y: [80, 160]}}
  - {name: O_gantry, kind: obstacle, aliases: [gantry, the gantry crane, rail gantry], box: {x: [230, 240], y: [210, 220], z: [0, 50]}}
