# a flat sum of 202 terms: one nesting level, but more operations in a row than the limit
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
  inputs: {0-1: "t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t+t", 1-2: 10*t}
