# A 3-D harbor world for the translator's free-form dev set: piers, a dock and a buoy to
# inspect, two search areas, a customs checkpoint in front of a restricted terminal, a
# shipping lane, two no-fly berths and a gantry crane; dt = 1.0 s.
name: harbor
origin: {lat: 22.4810, lon: 113.9120, alt: 5.0}
dt: 1.0
workspace: {x: [0, 200], y: [0, 200], z: [0, 60]}
start: {position: [5, 5, 0]}
vehicle: m300_sim
regions:
  - {name: boathouse, kind: home, aliases: [home, launch site, boathouse pad], box: {x: [0, 10], y: [0, 10]}}
  - {name: pier 1, kind: target, aliases: [pier one, north pier], box: {x: [40, 50], y: [150, 180]}}
  - {name: pier 3, kind: target, aliases: [pier three], box: {x: [90, 100], y: [150, 180]}}
  - {name: dock B, kind: target, aliases: [dock bravo, dry dock], box: {x: [150, 175], y: [140, 160]}}
  - {name: red buoy, kind: target, aliases: [buoy 4, red marker], box: {x: [120, 125], y: [100, 105]}}
  - {name: fuel jetty, kind: target, aliases: [jetty], box: {x: [20, 35], y: [90, 100]}}
  - {name: outer anchorage, kind: search, aliases: [search area 1, anchorage], box: {x: [140, 195], y: [20, 60]}}
  - {name: breakwater reach, kind: search, aliases: [search area 2, breakwater], box: {x: [60, 110], y: [185, 200]}}
  - {name: harbor gate, kind: authorization, aliases: [customs gate, gate H], box: {x: [110, 115], y: [60, 65]}}
  - {name: container terminal, kind: restricted, aliases: [terminal, box yard], box: {x: [150, 190], y: [80, 120]}}
  - {name: channel lane, kind: corridor, aliases: [shipping channel, lane C], box: {x: [0, 60], y: [0, 200]}}
  - {name: naval berth, kind: no_fly, aliases: [no-fly zone 1, NFZ A], box: {x: [60, 85], y: [100, 130]}}
  - {name: gas berth, kind: no_fly, aliases: [no-fly zone 2, LNG berth], box: {x: [115, 140], y: [165, 195]}}
  - {name: gantry crane, kind: obstacle, aliases: [crane, gantry], box: {x: [160, 166], y: [125, 131], z: [0, 45]}}
