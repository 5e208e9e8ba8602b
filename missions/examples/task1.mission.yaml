# Paper Task 1: disjunctive intermediate targets with obstacle avoidance.
name: task1
instruction: >-
  The UAV must avoid the obstacle R_o1 and R_o2 before reaching a goal R_g. Along the way,
  the UAV must reach one of two intermediate targets R_t1 or R_t2.
stl: "(F_[0,50] R_t1 | F_[0,50] R_t2) & F_[0,50] R_g & G_[0,50] !R_o1 & G_[0,50] !R_o2"
world:
  name: task1
  origin: {lat: 22.5886, lon: 113.9706, alt: 30.0}
  dt: 1.0
  workspace: {x: [0, 100], y: [0, 100], z: [0, 50]}
  planar_altitude: 10.0
  start: {position: [5, 5]}
  regions:
    - {name: R_t1, kind: target, aliases: [target 1], box: {x: [15, 25], y: [60, 70]}}
    - {name: R_t2, kind: target, aliases: [target 2], box: {x: [65, 75], y: [15, 25]}}
    - {name: R_g, kind: goal, aliases: [goal], box: {x: [85, 95], y: [85, 95]}}
    - {name: R_o1, kind: obstacle, aliases: [obstacle 1], box: {x: [30, 50], y: [30, 55]}}
    - {name: R_o2, kind: obstacle, aliases: [obstacle 2], box: {x: [55, 80], y: [55, 75]}}
