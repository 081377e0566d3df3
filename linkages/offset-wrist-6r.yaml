# The FANUC-200iB geometry (fanuc-200ib.yaml) with a 60 mm offset d5 along axis 5: axes 4, 5
# and 6 no longer meet in a point, so the arm has no closed-form inverse (not wrist-partitioned)
# and its position analysis is the Newton continuation. Same motion as fanuc-200ib.yaml: the
# end-effector origin O6 follows a circle at constant orientation; dimensions in mm, proximal
# (Craig, "modified") DH parameters.
name: offset-wrist 6R
description: Serial 6R arm without a closed form (FANUC geometry, 60 mm wrist offset d5); O6 follows a circle at constant orientation.
units: {length: mm, angle: rad}

dh:
  convention: proximal      # T_{i-1,i} = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) TransZ(d_i)
  columns: [i, theta,  d,   a,   alpha]
  rows:                     # laid out as printed: row i holds theta_i, d_i, a_i, alpha_i
    - [0,    -,       -,   0,   0    ]
    - [1,    theta1,  350, 150, -pi/2]
    - [2,    theta2,  0,   250, 0    ]
    - [3,    theta3,  0,   75,  -pi/2]
    - [4,    theta4,  290, 0,   pi/2 ]
    - [5,    theta5,  60,  0,   -pi/2]
    - [6,    theta6,  80,  -,   -]
  # pairs are named 0-1 ... 5-6 (the pair between link i-1 and link i)

motion:
  time: {start: 0, stop: 2*pi, intervals: 360}
  end_effector:             # the origin O6 of frame 6 and the orientation of frame 6
    position: [300 + 50*sin(t), 200, 650 + 50*cos(t)]
    orientation:
      matrix: [[0,         0,          1],
               [sqrt(2)/2, -sqrt(2)/2, 0],
               [sqrt(2)/2, sqrt(2)/2,  0]]
  branch:                   # Newton starts here at t = 0 (the FANUC branch, moved by the offset)
    near: [0.7433959, -2.161115, 0.5648823, 1.598455, -0.7437477, -2.393769]
