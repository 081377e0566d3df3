# Offset slider-crank (an engine or pump mechanism). Dimensions (mm): crank O2A r = 50,
# connecting rod AB l = 200, offset e = 20 of the slider's line above the crank pivot; they are
# parameters (kinacc solve slider-crank --set crank=60).
# Drawn in the 'pairs' form at θ2 = 0 (A on the x axis); the slider pair S slides along x and
# its 'position' makes the reported value the slider's x coordinate, x_B = r cos θ2 +
# sqrt(l² − (e − r sin θ2)²); the rod angle θ3 = asin((e − r sin θ2)/l) gives A = θ3 − θ2 and
# B = −θ3 (the slider does not turn).
name: offset slider-crank
description: Offset slider-crank (crank 50, rod 200, offset 20 mm), crank turning once a second.
units: {length: mm, angle: deg}

parameters:
  crank: 50 mm                       # O2A
  rod: 200 mm                        # AB
  offset: 20 mm                      # of the slider's line above O2
  bx: crank + sqrt(rod**2 - offset**2)     # B in the drawing (θ2 = 0)

fixed: ground
pairs:
  - {name: O2, type: R, joins: [ground, crank], axis: [0, 0, 1], point: [0, 0, 0]}
  - {name: A, type: R, joins: [crank, rod], axis: [0, 0, 1], point: [crank, 0, 0],
     position: asin(offset/rod) rad}
  - {name: B, type: R, joins: [rod, slider], axis: [0, 0, 1], point: [bx, offset, 0],
     position: -asin(offset/rod) rad}
  - {name: S, type: P, joins: [ground, slider], axis: [1, 0, 0], position: bx}

motion:
  time: {start: 0, stop: 1, intervals: 360}
  inputs:
    O2: 360*t
