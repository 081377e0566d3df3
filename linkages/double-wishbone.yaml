# A double-wishbone front suspension (left side; x forward, y outward, z up; mm), driven by
# wheel travel: the lower wishbone turns ±12° about its inner pivot axis on the chassis, which
# moves the wheel centre up and down by about ±85 mm. Ball joints (S) join the upright to the
# wishbones and to the steering tie rod, whose inner end sits on the (fixed) rack.
# What it shows: the tie rod, held only by two ball joints, has an idle freedom — its spin
# about its own axis — which kinacc reports and holds; and the ball joints' Adams-style
# accelerations differ from the relative ones, because the wishbones they ride on turn.
name: double-wishbone suspension
description: Double-wishbone front suspension with a steering tie rod, driven by wheel travel.
units: {length: mm, angle: deg}

fixed: chassis
links: [chassis, lower, upper, upright, tierod]
pairs:
  - {name: lower-pivot, type: R, joins: [chassis, lower], axis: [1, 0, 0], point: [0, 300, 200]}
  - {name: upper-pivot, type: R, joins: [chassis, upper], axis: [1, 0, 0.1], point: [0, 380, 480]}
  - {name: lower-ball, type: S, joins: [lower, upright], point: [0, 700, 180]}
  - {name: upper-ball, type: S, joins: [upper, upright], point: [20, 660, 500]}
  - {name: rack-end, type: S, joins: [chassis, tierod], point: [-150, 320, 260]}
  - {name: steering-ball, type: S, joins: [tierod, upright], point: [-140, 680, 250]}

motion:
  time: {start: 0, stop: 1, intervals: 120}
  inputs: {lower-pivot: 12*sin(2*pi*t)}
