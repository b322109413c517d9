fx: 554.256
fy: 554.256
cx: 319.5
cy: 239.5
baseline_m: 0.12
width: 4
height: 3
robot_from_cam: [0, 0, 1, 0, -1, 0, 0, 0, 0, -1, 0, 0.5, 0, 0, 0, 1]
