# a motion lasting 1e-300 s
name: planar four-bar
units: {length: mm, angle: deg}
fixed: ground
pairs:
  - {name: O2, type: R, joins: [ground, crank], axis: [0, 0, 1], point: [0, 0, 0]}
  - {name: A, type: R, joins: [crank, coupler], axis: [0, 0, 1], point: [40, 0, 0]}
  - {name: B, type: R, joins: [coupler, rocker], axis: [0, 0, 1],
     point: [410/3, sqrt(6400 - (110/3)**2), 0]}
  - {name: O4, type: R, joins: [ground, rocker], axis: [0, 0, 1], point: [100, 0, 0]}
motion:
  time: {start: 0, stop: 1e-300, intervals: 10}
  inputs:
    O2: 360*t
