# Planar 3-RPR parallel manipulator: the inverse task of a parallel mechanism. Three legs join
# the ground to a triangular platform, each a revolute pair at the base point a_i, a prismatic
# pair along the leg (its value the leg length |a_i b_i|) and a revolute pair at the platform
# point b_i. Base points on a circle of radius 400 mm at 90°, 210°, 330°; platform points on a
# circle of radius 120 mm at 150°, 270°, 30° (drawn with the platform centred at the origin,
# unrotated). Two loops, nine pairs: mobility 9 − 2·3 = 3, and the platform's planar pose
# (x, y and the rotation about z) gives the three equations that determine every pair. The
# leg lengths follow the closed form l_i = |p + R b_i − a_i| (tests/test_tasks.py).
name: planar 3-RPR
description: Planar 3-RPR parallel manipulator, inverse task; the platform centre moves on a Lissajous curve while it rocks ±0.2 rad.
units: {length: mm, angle: deg}

parameters:
  leg: sqrt(126400) mm             # |a_i b_i| in the drawing, the same for all three legs

fixed: ground
pairs:
  - {name: A1,   type: R, joins: [ground, cylinder1], axis: [0, 0, 1], point: [0, 400, 0]}
  - {name: leg1, type: P, joins: [cylinder1, rod1], axis: [-60*sqrt(3), -340, 0],
     point: [0, 400, 0], position: leg}
  - {name: B1,   type: R, joins: [rod1, platform], axis: [0, 0, 1], point: [-60*sqrt(3), 60, 0]}
  - {name: A2,   type: R, joins: [ground, cylinder2], axis: [0, 0, 1], point: [-200*sqrt(3), -200, 0]}
  - {name: leg2, type: P, joins: [cylinder2, rod2], axis: [200*sqrt(3), 80, 0],
     point: [-200*sqrt(3), -200, 0], position: leg}
  - {name: B2,   type: R, joins: [rod2, platform], axis: [0, 0, 1], point: [0, -120, 0]}
  - {name: A3,   type: R, joins: [ground, cylinder3], axis: [0, 0, 1], point: [200*sqrt(3), -200, 0]}
  - {name: leg3, type: P, joins: [cylinder3, rod3], axis: [-140*sqrt(3), 260, 0],
     point: [200*sqrt(3), -200, 0], position: leg}
  - {name: B3,   type: R, joins: [rod3, platform], axis: [0, 0, 1], point: [60*sqrt(3), 60, 0]}

end_effector: {link: platform, point: [0, 0, 0]}   # the platform centre; the tool axes are the ground's in the drawing

motion:
  time: {start: 0, stop: 2*pi, intervals: 360}
  end_effector:                   # the platform's pose: its centre p(t) and R = RotZ(φ(t))
    position: [30*sin(t), 20*sin(2*t), 0]
    orientation: {axis: [0, 0, 1], angle: 0.2*sin(t) rad}
