# Paper Task 3: an obstacle between start and goal, goal within 20 s: infeasible, to be repaired.
name: task3
instruction: The UAV must always avoid the obstacle region R_o and reach the goal region R_g within 20 s.
stl: "G_[0,40] !R_o & F_[0,20] R_g"
world:
  name: task3
  origin: {lat: 22.5886, lon: 113.9706, alt: 30.0}
  dt: 1.0
  workspace: {x: [0, 100], y: [0, 100], z: [0, 50]}
  planar_altitude: 10.0
  start: {position: [5, 50]}
  regions:
    - {name: R_o, kind: obstacle, aliases: [obstacle, obstacle region], box: {x: [35, 65], y: [25, 75]}}
    - {name: R_g, kind: goal, aliases: [goal, goal region], box: {x: [85, 95], y: [45, 55]}}
