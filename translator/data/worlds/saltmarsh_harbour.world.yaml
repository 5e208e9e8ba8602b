# Port and harbour patrol (evaluation world of freeform_new3, 2-D at a fixed 30 m).
# The inner harbour lane runs east along the quayside from the harbour master's pad to the
# fuel jetty; the berths, the stack yard and the breakwater lie north of it.
name: saltmarsh_harbour
origin: {lat: 50.7978, lon: -1.1089, alt: 3.0}
dt: 1.0
workspace: {x: [0, 600], y: [0, 500], z: [0, 100]}
planar_altitude: 30.0
start: {position: [40, 40]}
vehicle: m300_sim
regions:
  - {name: harbour_master_pad, kind: home, aliases: [harbour master], box: {x: [20, 60], y: [20, 60]}}
  - {name: inner_harbour_lane, kind: corridor, aliases: [harbour lane], box: {x: [0, 600], y: [0, 80]}}
  - {name: tug_pontoon, kind: waypoint, box: {x: [250, 280], y: [40, 70]}}
  - {name: fuel_jetty, kind: target, box: {x: [480, 510], y: [20, 50]}}
  - {name: berth_three, kind: target, aliases: [berth 3], box: {x: [100, 140], y: [150, 190]}}
  - {name: berth_seven, kind: target, aliases: [berth 7], box: {x: [300, 340], y: [280, 320]}}
  - {name: container_stack_yard, kind: search, aliases: [stack yard], box: {x: [300, 420], y: [100, 180]}}
  - {name: fishing_quay, kind: search, box: {x: [20, 100], y: [250, 320]}}
  - {name: outer_breakwater_light, kind: waypoint, aliases: [breakwater light], box: {x: [540, 570], y: [440, 470]}}
  - {name: ferry_ramp, kind: landing, box: {x: [520, 560], y: [110, 150]}}
  - {name: port_security_gate, kind: authorization, aliases: [security gate], box: {x: [180, 210], y: [100, 130]}}
  - {name: customs_bonded_zone, kind: restricted, aliases: [bonded zone], box: {x: [200, 280], y: [380, 460]}}
  - {name: lng_tanker_exclusion, kind: no_fly, aliases: [tanker exclusion], box: {x: [400, 500], y: [300, 400]}}
  - {name: cruise_terminal_roof, kind: no_fly, box: {x: [150, 230], y: [200, 260]}}
  - {name: ship_to_shore_cranes, kind: obstacle, aliases: [gantry cranes], box: {x: [440, 470], y: [150, 250]}}
  - {name: port_limits, kind: geofence, box: {x: [0, 600], y: [0, 500]}}
