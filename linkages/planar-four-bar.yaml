# Planar four-bar, crank-rocker. Dimensions (mm): ground O2O4 d = 100, crank O2A a = 40,
# coupler AB b = 120, rocker O4B c = 80 — Grashof (s + l = 160 < p + q = 180), the crank is the
# shortest link, so it turns fully and the rocker swings between 54.9° and 128.7°.
# The four lengths are parameters (kinacc solve planar-four-bar --set crank=50); the drawing
# follows from them. Drawn in the 'pairs' form at the reference configuration θ2 = 0 (A on the
# ground line, B above it, the "open" assembly); each pair's 'position' there makes the reported
# angles the textbook ones: O2 = θ2, A = θ3 − θ2, B = θ4 − θ3, O4 = θ4 (link angles from the
# ground line O2O4).
name: planar four-bar
description: Planar crank-rocker (40/120/80 mm on a 100 mm ground), crank turning once a second.
units: {length: mm, angle: deg}

parameters:
  ground: 100 mm                     # O2O4
  crank: 40 mm                       # O2A
  coupler: 120 mm                    # AB
  rocker: 80 mm                      # O4B
  # the drawing at θ2 = 0: A = (crank, 0), B = (bx, height) with |AB| = coupler, |O4B| = rocker
  reach: ground - crank                                        # |AO4|
  bx: (coupler**2 - rocker**2 + ground**2 - crank**2)/(2*reach)
  ahead: (coupler**2 - rocker**2 + reach**2)/(2*reach)         # bx − crank
  beyond: (coupler**2 - rocker**2 - reach**2)/(2*reach)        # bx − ground
  height: sqrt(rocker**2 - beyond**2)

fixed: ground
links: [ground, crank, coupler, rocker]
pairs:
  - {name: O2, type: R, joins: [ground, crank], axis: [0, 0, 1], point: [0, 0, 0], position: 0}
  - name: A
    type: R
    joins: [crank, coupler]
    axis: [0, 0, 1]
    point: [crank, 0, 0]
    position: atan2(height, ahead) rad                            # θ3 − θ2
  - name: B
    type: R
    joins: [coupler, rocker]
    axis: [0, 0, 1]
    point: [bx, height, 0]
    position: atan2(height, beyond) - atan2(height, ahead) rad
  - name: O4
    type: R
    joins: [ground, rocker]
    axis: [0, 0, 1]
    point: [ground, 0, 0]
    position: atan2(height, beyond) rad                           # θ4

motion:
  time: {start: 0, stop: 1, intervals: 360}
  inputs:
    O2: 360*t               # one turn per second: ω2 = 2π rad/s
  # no 'branch': the motion starts in the assembly nearest the drawn one (the open assembly)
