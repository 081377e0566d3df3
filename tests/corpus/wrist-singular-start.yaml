# the FANUC starting exactly at an elbow singularity (cond(J) ~ 1e12): no grid can help
name: FANUC-200iB
description: Serial 6R wrist-partitioned arm; the end-effector origin O6 follows a circle at constant orientation.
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
    - [5,    theta5,  0,   0,   -pi/2]
    - [6,    theta6,  80,  -,   -]
  # pairs are named 0-1 ... 5-6 (the pair between link i-1 and link i)

motion:
  time: {start: 0, stop: pi, intervals: 360}
  end_effector:             # the origin O6 of frame 6 and the orientation of frame 6
    position: [51.651189230194184 + 20*sin(t), -25.771678032004072, 921.9501348978331 + 20*(cos(t) - 1)]
    orientation:
      matrix: [[-0.7173670883080775, -0.26178927559191445, 0.6456398654028822],
               [0.0549579719057518, -0.9450934302345277, -0.32214597537691],
               [0.6945243566185406, -0.19561386278225462, 0.6923663298796437]]
  branch:                   # the inverse solution the motion starts nearest to, at t = 0
    near: [0.737815, -2.079407, -0.9035912074765308, 1.787951, -0.759903, -2.651654]
