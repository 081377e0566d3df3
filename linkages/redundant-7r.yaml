# A redundant seven-revolute arm with the proportions of the KUKA LBR iiwa 7 R800 (distal DH:
# d1 = 340, d3 = 400, d5 = 400, d7 = 126 mm, all a = 0, twists alternating ±90°): the tool follows
# a circle while tilting. A pose prescribes six pairs, so the seventh, 2-3 (the upper arm's
# rotation), is prescribed under 'inputs' beside 'end_effector'; without it kinacc refuses the
# task with the counts (a continuum of solutions). The elbow 3-4 could not serve: the pose fixes
# the shoulder–wrist distance, which fixes the elbow.
name: redundant 7R arm
description: Redundant 7R arm (LBR iiwa proportions); tool on a circle, one pair prescribed beside the pose.
units: {length: mm, angle: rad}

dh:
  convention: distal        # T_{i-1,i} = RotZ(theta_i) TransZ(d_i) TransX(a_i) RotX(alpha_i)
  columns: [i, theta,  d,    a, alpha]
  rows:
    - [1,    theta1,  340,  0, pi/2 ]
    - [2,    theta2,  0,    0, -pi/2]
    - [3,    theta3,  400,  0, pi/2 ]
    - [4,    theta4,  0,    0, -pi/2]
    - [5,    theta5,  400,  0, pi/2 ]
    - [6,    theta6,  0,    0, -pi/2]
    - [7,    theta7,  126,  0, 0    ]
  # pairs are named 0-1 ... 6-7

motion:
  time: {start: 0, stop: 4, intervals: 200}
  inputs: {2-3: 0.4*sin(pi*t/2)}    # the redundancy: the upper arm swings while the tool moves
  end_effector:             # the origin O7 of frame 7 and its orientation
    position: [400 + 100*cos(pi*t/2), 100*sin(pi*t/2), 300]
    orientation:
      rpy: [pi, 0.3*sin(pi*t/2), 0]
