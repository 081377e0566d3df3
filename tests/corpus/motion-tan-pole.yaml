# tan(t) passes its pole at pi/2 between two samples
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
  inputs: {0-1: "tan(t) rad", 1-2: 10*t}
