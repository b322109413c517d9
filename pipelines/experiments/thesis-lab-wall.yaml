# The thesis's laboratory experiment: five stationary snapshots about 100 cm apart toward a
# textured wall; odometry alone against KLT features matched in stereo and tracked (thesis
# Tables 1, 2 and 4).
name: thesis-lab-wall
description: odometry vs KLT stereo landmarks on the lab-wall experiment (thesis Tables 1, 2, 4)
sequences:
  - { spec: "synthetic:lab-wall", label: lab-wall }
variants:
  - { pipeline: ../encoder-only.yaml, label: Odometry }
  - { pipeline: ../thesis-klt.yaml, label: KLT stereo }
tables: [ thesis_locations, thesis_statistics, ate ]
repeats: 1
render: true
