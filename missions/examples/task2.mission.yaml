# Paper Task 2: authorization region before a restricted corridor, three obstacles.
name: task2
instruction: >-
  The UAV must enter designated authorization region R_k before it is allowed to pass through
  the restricted corridor R_d and finally reach the target location R_g. Throughout the mission,
  the UAV is required to avoid obstacle R_o1, R_o2 and R_o3.
stl: "(!R_d U_[0,60] R_k) & F_[0,60] R_g & G_[0,60] !R_o1 & G_[0,60] !R_o2 & G_[0,60] !R_o3"
world:
  name: task2
  origin: {lat: 22.5886, lon: 113.9706, alt: 30.0}
  dt: 1.0
  workspace: {x: [0, 100], y: [0, 100], z: [0, 50]}
  planar_altitude: 10.0
  start: {position: [5, 5]}
  regions:
    - {name: R_k, kind: authorization, aliases: [authorization region], box: {x: [5, 15], y: [45, 55]}}
    - {name: R_d, kind: corridor, aliases: [restricted corridor, corridor], box: {x: [45, 60], y: [40, 60]}}
    - {name: R_g, kind: goal, aliases: [goal, target location], box: {x: [85, 95], y: [45, 55]}}
    - {name: R_o1, kind: obstacle, aliases: [obstacle 1], box: {x: [45, 60], y: [0, 40]}}
    - {name: R_o2, kind: obstacle, aliases: [obstacle 2], box: {x: [45, 60], y: [60, 100]}}
    - {name: R_o3, kind: obstacle, aliases: [obstacle 3], box: {x: [20, 35], y: [20, 35]}}
