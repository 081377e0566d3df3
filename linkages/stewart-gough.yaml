# A Stewart–Gough platform: six U-P-S legs between a base and a moving platform, the inverse
# task (the platform's pose prescribed, the six leg lengths solved). Lengths in mm, angles in
# rad. Base joint centres a_i on a circle of radius 500 in z = 0 at -15°, 15°, 105°, 135°,
# 225°, 255° (legs 1…6); platform joint centres b_i, in the platform frame, on a circle of
# radius 300 in its plane z = 0 at -45°, 45°, 75°, 165°, 195°, 285°. Leg i: a universal joint
# at a_i (a vertical axis in the base, then a horizontal one across the leg), a prismatic
# pair leg1…leg6 along the leg (its value is the leg length |a_i b_i|), a spherical joint at
# b_i. The platform frame's origin follows p(t) = (20 sin t, 30 sin 2t, 600 + 40 sin 1.5t)
# and its orientation is R = RotZ(yaw) RotY(pitch) RotX(roll), roll = 0.1 sin t,
# pitch = 0.08 cos t, yaw = 0.15 sin(t/2). The leg lengths are the closed form
# l_i = |p + R b_i − a_i| (tests/test_stewart.py checks them and their derivatives).
# Drawn with the platform level at height 600 (every link frame is the ground frame there).
name: Stewart-Gough platform
description: Stewart–Gough platform (six U-P-S legs), inverse task along a 6-DOF platform motion.
units: {length: mm, angle: rad}

parameters:
  base: 500 mm                 # radius of the base joint circle
  top: 300 mm                  # radius of the platform joint circle
  height: 600 mm               # the platform frame's height in the drawing
  # leg 1: a1 at -15°, b1 at -45°
  ax1: base*cos(-15*pi/180)
  ay1: base*sin(-15*pi/180)
  bx1: top*cos(-45*pi/180)
  by1: top*sin(-45*pi/180)
  # leg 2: a2 at 15°, b2 at 45°
  ax2: base*cos(15*pi/180)
  ay2: base*sin(15*pi/180)
  bx2: top*cos(45*pi/180)
  by2: top*sin(45*pi/180)
  # leg 3: a3 at 105°, b3 at 75°
  ax3: base*cos(105*pi/180)
  ay3: base*sin(105*pi/180)
  bx3: top*cos(75*pi/180)
  by3: top*sin(75*pi/180)
  # leg 4: a4 at 135°, b4 at 165°
  ax4: base*cos(135*pi/180)
  ay4: base*sin(135*pi/180)
  bx4: top*cos(165*pi/180)
  by4: top*sin(165*pi/180)
  # leg 5: a5 at 225°, b5 at 195°
  ax5: base*cos(225*pi/180)
  ay5: base*sin(225*pi/180)
  bx5: top*cos(195*pi/180)
  by5: top*sin(195*pi/180)
  # leg 6: a6 at 255°, b6 at 285°
  ax6: base*cos(255*pi/180)
  ay6: base*sin(255*pi/180)
  bx6: top*cos(285*pi/180)
  by6: top*sin(285*pi/180)

fixed: base
end_effector: {link: platform, point: [0, 0, height]}
pairs:
  - {name: U1, type: U, joins: [base, lower1], point: [ax1, ay1, 0],
     axes: [[0, 0, 1], [ay1 - by1, bx1 - ax1, 0]]}
  - {name: leg1, type: P, joins: [lower1, upper1], axis: [bx1 - ax1, by1 - ay1, height],
     position: sqrt((bx1 - ax1)**2 + (by1 - ay1)**2 + height**2)}
  - {name: S1, type: S, joins: [upper1, platform], point: [bx1, by1, height]}
  - {name: U2, type: U, joins: [base, lower2], point: [ax2, ay2, 0],
     axes: [[0, 0, 1], [ay2 - by2, bx2 - ax2, 0]]}
  - {name: leg2, type: P, joins: [lower2, upper2], axis: [bx2 - ax2, by2 - ay2, height],
     position: sqrt((bx2 - ax2)**2 + (by2 - ay2)**2 + height**2)}
  - {name: S2, type: S, joins: [upper2, platform], point: [bx2, by2, height]}
  - {name: U3, type: U, joins: [base, lower3], point: [ax3, ay3, 0],
     axes: [[0, 0, 1], [ay3 - by3, bx3 - ax3, 0]]}
  - {name: leg3, type: P, joins: [lower3, upper3], axis: [bx3 - ax3, by3 - ay3, height],
     position: sqrt((bx3 - ax3)**2 + (by3 - ay3)**2 + height**2)}
  - {name: S3, type: S, joins: [upper3, platform], point: [bx3, by3, height]}
  - {name: U4, type: U, joins: [base, lower4], point: [ax4, ay4, 0],
     axes: [[0, 0, 1], [ay4 - by4, bx4 - ax4, 0]]}
  - {name: leg4, type: P, joins: [lower4, upper4], axis: [bx4 - ax4, by4 - ay4, height],
     position: sqrt((bx4 - ax4)**2 + (by4 - ay4)**2 + height**2)}
  - {name: S4, type: S, joins: [upper4, platform], point: [bx4, by4, height]}
  - {name: U5, type: U, joins: [base, lower5], point: [ax5, ay5, 0],
     axes: [[0, 0, 1], [ay5 - by5, bx5 - ax5, 0]]}
  - {name: leg5, type: P, joins: [lower5, upper5], axis: [bx5 - ax5, by5 - ay5, height],
     position: sqrt((bx5 - ax5)**2 + (by5 - ay5)**2 + height**2)}
  - {name: S5, type: S, joins: [upper5, platform], point: [bx5, by5, height]}
  - {name: U6, type: U, joins: [base, lower6], point: [ax6, ay6, 0],
     axes: [[0, 0, 1], [ay6 - by6, bx6 - ax6, 0]]}
  - {name: leg6, type: P, joins: [lower6, upper6], axis: [bx6 - ax6, by6 - ay6, height],
     position: sqrt((bx6 - ax6)**2 + (by6 - ay6)**2 + height**2)}
  - {name: S6, type: S, joins: [upper6, platform], point: [bx6, by6, height]}

motion:
  time: {start: 0, stop: 2*pi, intervals: 360}
  end_effector:                # the platform frame: origin p(t), orientation R(t)
    position: [20*sin(t), 30*sin(2*t), 600 + 40*sin(1.5*t)]
    orientation:
      rpy: [0.1*sin(t), 0.08*cos(t), 0.15*sin(t/2)]     # R = RotZ(yaw) RotY(pitch) RotX(roll)
