# Every pipeline on KITTI odometry sequence 06 (encoders simulated from the ground truth). The
# dataset path is relative to this file: the repository's sibling folder shared/data.
name: kitti-06
description: all pipelines on KITTI odometry 06
sequences:
  - { spec: "kitti:../../../shared/data/kitti-odometry/sequences/06", label: "06" }
variants:
  - ../encoder-only.yaml
  - ../first-slice.yaml
  - ../thesis-klt.yaml
  - ../kim-feature-matching.yaml
  - ../kim-proposed.yaml
  - ../orb-pnp-ekf.yaml
  - ../orb-bm-rigid-ekf.yaml
tables: [ ate, rpe, kitti_drift, runtime ]
repeats: 1
render: true
