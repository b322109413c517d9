# Every pipeline on the KITTI odometry 06 clip (51 frames, about 60 m), twice: with wheel encoders
# simulated from the ground truth (with the faults of real ones: per-wheel scale error, slip in
# turns, quantisation; the report's notes state them) and without any (vision only). So each
# pipeline's vision-only run stands beside its fused one, and encoder-only shows what the
# encoders alone give. Pipelines that need wheel odometry (encoder-only, the thesis-klt
# pipelines, the ICP pipelines) are refused on the vision-only sequence before their first frame;
# the report lists them as refused.
name: kitti-06
description: all pipelines on KITTI odometry 06, fused with simulated encoders and vision only
sequences:
  - { spec: "kitti:../../../shared/data/kitti-odometry/sequences/06", label: "06 fused" }
  - { spec: "kitti:../../../shared/data/kitti-odometry/sequences/06?simulate_encoders=false",
      label: "06 vision only" }
variants:
  - ../encoder-only.yaml
  - ../first-slice.yaml
  - ../thesis-klt.yaml
  - ../kim-feature-matching.yaml
  - ../kim-proposed.yaml
  - ../orb-pnp-ekf.yaml
  - ../orb-bm-rigid-ekf.yaml
  - ../stereo-vo.yaml
  - ../stereo-vo-ekf.yaml
  - ../thesis-klt-strong.yaml
  - ../kim-feature-matching-increment.yaml
  - ../kim-proposed-increment.yaml
tables: [ ate, ate_unaligned, rpe, kitti_drift, runtime ]
repeats: 1
render: true
