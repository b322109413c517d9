# Kim & Kim, feature-map stereo EKF: Tables 1 and 2. Encoders alone, feature matching, and the
# proposed block-matching recovery of unmatched features, over the five straight runs (the
# synthetic `straight` scenario's seeds 1..5 stand for the paper's five experiments; their
# encoders carry the paper's Encoder faults, see the scenario). "Feature Matching" and
# "Proposed" are the paper's method (ICP against the map from the fused pose, the absolute
# position in the EKF); the "(increment)" variants are the stronger relative-increment EKF.
name: kim-table1
description: encoder vs feature matching vs proposed (Kim et al., Tables 1 and 2)
sequences:
  - { spec: "synthetic:straight?seed=1", label: "Experiment 1" }
  - { spec: "synthetic:straight?seed=2", label: "Experiment 2" }
  - { spec: "synthetic:straight?seed=3", label: "Experiment 3" }
  - { spec: "synthetic:straight?seed=4", label: "Experiment 4" }
  - { spec: "synthetic:straight?seed=5", label: "Experiment 5" }
variants:
  - { pipeline: ../encoder-only.yaml, label: Encoder }
  - { pipeline: ../kim-feature-matching.yaml, label: Feature Matching }
  - { pipeline: ../kim-proposed.yaml, label: Proposed }
  - { pipeline: ../kim-feature-matching-increment.yaml, label: Feature Matching (increment) }
  - { pipeline: ../kim-proposed-increment.yaml, label: Proposed (increment) }
tables: [ paper_axis_errors, feature_counts, ate, rpe, runtime ]
repeats: 1
render: true
# THE PAPER'S OWN FIGURES, copied from its Tables 1 and 2 (not measured here): the report prints
# them in "paper" columns beside ours. Table 1's rows 2k-1 and 2k are experiment k's x and y
# error (mm: Average, Max, RMSE as printed; Max is a signed maximum); Table 2 the feature points
# a frame.
paper_figures:
  source: "Kim & Kim, Generation of Feature Map for Improving Localization of Mobile Robot based on Stereo Camera, Table 1 (mm) and Table 2 (feature points)"
  values:
    - { table: paper_axis_errors, sequence: "Experiment 1", variant: Encoder, x_average: 669, x_max: 903, x_rmse: 200, y_average: -3, y_max: 1, y_rmse: 1 }
    - { table: paper_axis_errors, sequence: "Experiment 1", variant: Feature Matching, x_average: 235, x_max: 592, x_rmse: 83, y_average: -2, y_max: 1, y_rmse: 1 }
    - { table: paper_axis_errors, sequence: "Experiment 1", variant: Proposed, x_average: 205, x_max: 447, x_rmse: 70, y_average: -1, y_max: 0, y_rmse: 1 }
    - { table: paper_axis_errors, sequence: "Experiment 2", variant: Encoder, x_average: 269, x_max: 617, x_rmse: 92, y_average: -3, y_max: 0, y_rmse: 1 }
    - { table: paper_axis_errors, sequence: "Experiment 2", variant: Feature Matching, x_average: 234, x_max: 928, x_rmse: 107, y_average: 1, y_max: 9, y_rmse: 1 }
    - { table: paper_axis_errors, sequence: "Experiment 2", variant: Proposed, x_average: 176, x_max: 505, x_rmse: 68, y_average: -2, y_max: 1, y_rmse: 1 }
    - { table: paper_axis_errors, sequence: "Experiment 3", variant: Encoder, x_average: 335, x_max: 652, x_rmse: 110, y_average: -2, y_max: 2, y_rmse: 1 }
    - { table: paper_axis_errors, sequence: "Experiment 3", variant: Feature Matching, x_average: 363, x_max: 1187, x_rmse: 151, y_average: 4, y_max: 11, y_rmse: 2 }
    - { table: paper_axis_errors, sequence: "Experiment 3", variant: Proposed, x_average: 114, x_max: 213, x_rmse: 38, y_average: 2, y_max: 3, y_rmse: 1 }
    - { table: paper_axis_errors, sequence: "Experiment 4", variant: Encoder, x_average: 406, x_max: 1434, x_rmse: 150, y_average: -3, y_max: 0, y_rmse: 1 }
    - { table: paper_axis_errors, sequence: "Experiment 4", variant: Feature Matching, x_average: 316, x_max: 1246, x_rmse: 131, y_average: -2, y_max: 2, y_rmse: 1 }
    - { table: paper_axis_errors, sequence: "Experiment 4", variant: Proposed, x_average: 245, x_max: 1740, x_rmse: 143, y_average: 2, y_max: 7, y_rmse: 1 }
    - { table: paper_axis_errors, sequence: "Experiment 5", variant: Encoder, x_average: 201, x_max: 548, x_rmse: 74, y_average: -3, y_max: 0, y_rmse: 1 }
    - { table: paper_axis_errors, sequence: "Experiment 5", variant: Feature Matching, x_average: 233, x_max: 530, x_rmse: 83, y_average: -3, y_max: 0, y_rmse: 1 }
    - { table: paper_axis_errors, sequence: "Experiment 5", variant: Proposed, x_average: 204, x_max: 520, x_rmse: 78, y_average: -2, y_max: 0, y_rmse: 1 }
    - { table: feature_counts, sequence: "Experiment 1", variant: Feature Matching, points_per_frame: 480 }
    - { table: feature_counts, sequence: "Experiment 1", variant: Proposed, points_per_frame: 3562 }
    - { table: feature_counts, sequence: "Experiment 2", variant: Feature Matching, points_per_frame: 456 }
    - { table: feature_counts, sequence: "Experiment 2", variant: Proposed, points_per_frame: 3242 }
    - { table: feature_counts, sequence: "Experiment 3", variant: Feature Matching, points_per_frame: 511 }
    - { table: feature_counts, sequence: "Experiment 3", variant: Proposed, points_per_frame: 3393 }
    - { table: feature_counts, sequence: "Experiment 4", variant: Feature Matching, points_per_frame: 420 }
    - { table: feature_counts, sequence: "Experiment 4", variant: Proposed, points_per_frame: 2708 }
    - { table: feature_counts, sequence: "Experiment 5", variant: Feature Matching, points_per_frame: 387 }
    - { table: feature_counts, sequence: "Experiment 5", variant: Proposed, points_per_frame: 2500 }
