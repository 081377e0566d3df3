# a spreadsheet formula as a pair name
name: planar four-bar
units: {length: mm, angle: deg}
fixed: ground
pairs:
  - {name: "=HYPERLINK(1)", type: R, joins: [ground, crank], axis: [0, 0, 1], point: [0, 0, 0]}
  - {name: A, type: R, joins: [crank, coupler], axis: [0, 0, 1], point: [40, 0, 0]}
  - {name: B, type: R, joins: [coupler, rocker], axis: [0, 0, 1],
     point: [410/3, sqrt(6400 - (110/3)**2), 0]}
  - {name: O4, type: R, joins: [ground, rocker], axis: [0, 0, 1], point: [100, 0, 0]}
motion:
  time: {start: 0, stop: 1, intervals: 36}
  inputs:
    "=HYPERLINK(1)": 360*t
