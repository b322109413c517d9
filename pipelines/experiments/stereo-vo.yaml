# Issue #16: the vision-only stereo-vo pipeline and its fused variant on the KITTI odometry 06
# clip (51 frames, about 60 m), beside the pipelines it is measured against, with the wheel
# encoders simulated from the ground truth (the kitti source's realistic model: per-wheel scale
# error, slip in turns, quantisation; the report's notes state them) and without any. Accuracy is
# against the official poses/06.txt (camera 0). encoder-only is refused on the vision-only
# sequence (it needs wheel odometry).
name: stereo-vo
description: stereo-vo and stereo-vo-ekf against encoder-only, first-slice and orb-pnp-ekf on KITTI 06
sequences:
  - { spec: "kitti:../../../shared/data/kitti-odometry/sequences/06", label: "06 fused" }
  - { spec: "kitti:../../../shared/data/kitti-odometry/sequences/06?simulate_encoders=false",
      label: "06 vision only" }
variants:
  - ../encoder-only.yaml
  - ../first-slice.yaml
  - ../orb-pnp-ekf.yaml
  - ../stereo-vo.yaml
  - ../stereo-vo-ekf.yaml
tables: [ ate, ate_unaligned, rpe, kitti_drift, runtime ]
repeats: 1
render: true
