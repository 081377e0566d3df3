# Spatial RSSR crank-rocker: a crank turning about the ground z axis drives, through a coupler
# with a ball joint at each end, a rocker turning about an axis parallel to ground x that the
# crank's axis does not meet. Dimensions (mm): crank O2A a = 40, coupler AB b = 150,
# rocker O4B c = 80, rocker pivot O4 = (-60, 120, 70). The crank turns fully; the rocker swings
# between 69.6° and 137.9°, measured about x from the direction -y.
# The coupler's spin about A–B moves nothing else: kinacc reports it as an idle freedom and
# holds it (in the joint B) instead of asking for a second input. A and B are reported as
# spherical joints: relative angular velocity and acceleration vectors, beside the
# Adams-style α# = α_rel + Ω_parent × ω_rel.
name: RSSR crank-rocker
description: Spatial RSSR crank-rocker (40/150/80 mm, skew axes), crank turning once a second.
units: {length: mm, angle: deg}

parameters:
  crank: 40 mm
  coupler: 150 mm
  rocker: 80 mm
  # the drawing at θ2 = 0: A = (crank, 0, 0); B = O4 + rocker (-cos φ0, 0, -sin φ0)·(y, z),
  # φ0 from P cos φ + Q sin φ + R = 0 (the assembly closure |AB| = coupler)
  P: -2*rocker*120
  Q: -2*rocker*70
  R: (crank + 60)**2 + 120**2 + 70**2 + rocker**2 - coupler**2
  phi0: 2*atan((-Q + sqrt(P**2 + Q**2 - R**2))/(R - P))

fixed: ground
links: [ground, crank, coupler, rocker]
pairs:
  - {name: O2, type: R, joins: [ground, crank],    axis: [0, 0, 1], point: [0, 0, 0]}
  - {name: A,  type: S, joins: [crank, coupler],   point: [crank, 0, 0]}
  - {name: B,  type: S, joins: [coupler, rocker],
     point: [-60, 120 - rocker*cos(phi0), 70 - rocker*sin(phi0)]}
  - {name: O4, type: R, joins: [ground, rocker],   axis: [1, 0, 0], point: [-60, 120, 70]}

motion:
  time: {start: 0, stop: 1, intervals: 360}
  inputs: {O2: 360*t}
