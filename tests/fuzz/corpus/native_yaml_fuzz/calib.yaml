fx: 554.256
fy: 554.256
cx: 319.5
cy: 239.5
baseline_m: 0.12
width: 4
height: 3
robot_from_cam:
  translation: [0, 0, 0.5]
  quaternion: [0.5, -0.5, 0.5, -0.5]
