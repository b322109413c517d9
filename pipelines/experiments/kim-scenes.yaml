# Kim & Kim's Table 2 question on different scenes: how many more stereo points the proposed
# block-matching recovery keeps than feature matching alone, and what that does to the position
# error. The gain is about one over the share of features that descriptor matching keeps, which
# the scene decides: distinctive textures (the synthetic rooms) keep about half, a corridor of
# one repeated motif or KITTI's foliage and road far fewer. Encoders alone for reference.
name: kim-scenes
description: feature matching vs proposed on rooms, a corridor, a loop and KITTI 06
sequences:
  - { spec: "synthetic:straight?seed=1", label: "straight" }
  - { spec: "synthetic:loop?seed=1&frames=150", label: "loop" }
  - { spec: "synthetic:corridor?seed=1&frames=150", label: "corridor" }
  - { spec: "kitti:../../../shared/data/kitti-odometry/sequences/06", label: "KITTI 06" }
variants:
  - { pipeline: ../encoder-only.yaml, label: Encoder }
  - { pipeline: ../kim-feature-matching.yaml, label: Feature Matching }
  - { pipeline: ../kim-proposed.yaml, label: Proposed }
tables: [ feature_counts, ate, rpe, runtime ]
repeats: 1
render: true
