# Watt II six-bar: two four-bars in series, two loops, seven revolute pairs (mobility
# 3·(6 − 1) − 2·7 = 1). Loop 1 is the crank-rocker of planar-four-bar.yaml (ground 100,
# crank 40, coupler 120, rocker 80 mm); the rocker is a ternary link whose second arm O4C = 50 mm
# drives loop 2: coupler CD = 100, output O6D = 60 mm, ground O4O6 = 110 mm. Both loops stay
# clear of toggle over the whole crank turn (transmission angles 26°–86° and 34°–73°).
# The lengths are parameters (kinacc solve six-bar --set crank=45); the drawing follows from them.
# Reference configuration θ2 = 0; positions other than the crank's default to 0, so the
# reported values are the displacements from this drawing.
name: Watt six-bar
description: Watt II six-bar (two four-bars in series), crank turning once a second; the 'pairs' form.
units: {length: mm, angle: deg}

parameters:
  ground: 100 mm                     # O2O4
  crank: 40 mm                       # O2A
  coupler: 120 mm                    # AB
  rocker: 80 mm                      # O4B
  arm: 50 mm                         # O4C, the rocker's second arm (along the ground line)
  link5: 100 mm                      # CD
  output: 60 mm                      # O6D
  ground2: 110 mm                    # O4O6
  # the drawing at θ2 = 0: B above the ground line with |AB| = coupler, |O4B| = rocker; C on it,
  # D above it with |CD| = link5, |O6D| = output
  reach: ground - crank                                        # |AO4|
  bx: (coupler**2 - rocker**2 + ground**2 - crank**2)/(2*reach)
  by: sqrt(rocker**2 - ((coupler**2 - rocker**2 - reach**2)/(2*reach))**2)
  cx: ground + arm
  o6x: ground + ground2
  gap: o6x - cx                                                # |CO6|
  dx: (link5**2 - output**2 + o6x**2 - cx**2)/(2*gap)
  dy: sqrt(output**2 - ((link5**2 - output**2 - gap**2)/(2*gap))**2)

fixed: ground
pairs:
  - {name: O2, type: R, joins: [ground, crank],   axis: [0, 0, 1], point: [0, 0, 0]}
  - {name: A,  type: R, joins: [crank, coupler],  axis: [0, 0, 1], point: [crank, 0, 0]}
  - {name: B,  type: R, joins: [coupler, rocker], axis: [0, 0, 1], point: [bx, by, 0]}
  - {name: O4, type: R, joins: [ground, rocker],  axis: [0, 0, 1], point: [ground, 0, 0]}
  - {name: C,  type: R, joins: [rocker, link5],   axis: [0, 0, 1], point: [cx, 0, 0]}
  - {name: D,  type: R, joins: [link5, output],   axis: [0, 0, 1], point: [dx, dy, 0]}
  - {name: O6, type: R, joins: [ground, output],  axis: [0, 0, 1], point: [o6x, 0, 0]}

motion:
  time: {start: 0, stop: 1, intervals: 360}
  inputs:
    O2: 360*t
