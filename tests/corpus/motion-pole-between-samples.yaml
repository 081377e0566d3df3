# a pole at t = 1, between the grid instants 0.667 and 1.33: the samples alone miss it
name: planar 2R arm
units: {length: mm, angle: deg}
dh:
  convention: distal
  columns: [i, theta, d, a, alpha]
  rows:
    - [1, theta1, 0, 300, 0]
    - [2, theta2, 0, 200, 0]
motion:
  time: {start: 0, stop: 2, intervals: 3}
  inputs: {0-1: "300 + 1/(t-1)", 1-2: 10*t}
