# The thesis's laboratory experiment: five stationary snapshots about 100 cm apart toward a
# textured wall; odometry alone against KLT features matched in stereo and tracked (thesis
# Tables 1-4). The synthetic lab wall has the thesis's optics and mounting on a fixed rig in place
# of its active head (384x288 px, f = 990.4 px, 21.9 deg, baseline 25.2 cm, 79 cm high) and
# encoders scripted to read the thesis's Table 2 odometry (see the scenario's description in
# each run's manifest). Two KLT variants: the thesis's KLT parameters, and a stronger tracker.
name: thesis-lab-wall
description: odometry vs KLT stereo landmarks on the lab-wall experiment (thesis Tables 1-4)
sequences:
  # groundtruth_depth: the source renders each left image's true depth, so that every run writes
  # its features' true 3D positions (feature_truth.csv, for Table 3).
  - { spec: "synthetic:lab-wall?groundtruth_depth=true", label: lab-wall }
variants:
  - { pipeline: ../encoder-only.yaml, label: Odometry }
  - { pipeline: ../thesis-klt.yaml, label: KLT stereo }
  - { pipeline: ../thesis-klt-strong.yaml, label: KLT stereo (strong tracker) }
tables: [ thesis_locations, thesis_features, thesis_statistics, ate ]
repeats: 1
render: true
# THE THESIS'S OWN FIGURES, copied from its Tables 1-4 and its localization results: printed
# beside the workbench's tables, never computed here and never compared automatically.
paper_values:
  thesis_locations:
    source: "The thesis's values (Tables 1, 2; vision)"
    note: "Table 1 x includes the start offset 257.5 cm; Table 2 z starts at 0.1; Vision: the robot displacement the thesis's vision computed for the step to that location, none at locations 3 and 4"
    columns: [T1 x, T1 z, T2 theta, T2 x, T2 z, T2 wall, Vision dx, Vision dz]
    rows:
      - [257.5, 0, "0.00", 0, 0.1, 721.5, "", ""]
      - [257.5, 100, 359.47, 7, 98.5, 623.1, 12.8, 95.7]
      - [264.0, 199, 359.16, 18, 196.8, 524.8, 3.1, 90.4]
      - [269.5, 298, 358.80, 34, 295.0, 426.6, "-", "-"]
      - [275.5, 400, 358.48, 59, 398.4, 323.2, "-", "-"]
  thesis_features:
    source: "The thesis's values (Table 3)"
    note: "x, y on the front wall from its bottom-left corner, z the distance; the thesis: average error 0.3 cm in x, 9 cm vertically"
    columns: [Feature, x, y, z, Real x, Real y, dx, dy]
    rows:
      - [0, 210.1712, 124.4368, 733.8098, 210.9, 134.0, -0.7, -9.6]
      - [2, 198.1255, 252.3184, 707.7735, 194.5, 259.0, 3.6, -6.7]
      - [3, 213.7301, 252.5516, 708.869, 214.5, 259.0, -0.8, -6.4]
      - [4, 281.4418, 190.4332, 655.2688, 281.5, 212.0, -0.1, -21.6]
      - [5, 277.3173, 142.9643, 724.0054, 277.3, 148.0, 0.0, -5.0]
      - [6, 245.7721, 169.7695, 739.1494, 244.0, 178.5, 1.8, -8.7]
      - [8, 277.4464, 126.1343, 720.4741, 277.3, 138.0, 0.1, -11.9]
      - [9, 264.5356, 167.4504, 719.7704, 264.9, 178.5, -0.4, -11.0]
      - [11, 232.0163, 209.9571, 753.4997, 232.5, 217.0, -0.5, -7.0]
      - [13, 277.4094, 185.1026, 730.7184, 275.3, 194.0, 2.1, -8.8]
      - [14, 205.1867, 238.3834, 710.5756, 204.5, 241.5, 0.7, -3.1]
      - [15, 354.0995, 208.4073, 747.6114, 356.0, 217.0, -1.9, -8.6]
  thesis_statistics:
    source: "The thesis's values (Table 4)"
    columns: [Found, Matched, Tracked, Used]
    rows:
      - ["22,25", 16, "", ""]
      - ["25,23", 18, 5, 4]
      - ["25,16", 12, 8, 5]
      - ["25,08", 9, 2, "-"]
      - ["", 4, 1, "-"]
