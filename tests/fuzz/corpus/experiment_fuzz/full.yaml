name: exp
description: two variants, three sequences
sequences:
  - synthetic:straight?seed=1
  - { spec: "synthetic:straight?seed=2&noise_px=0.5", label: "Experiment 2" }
  - kitti:./seq
  - seq
variants:
  - a.yaml
  - { pipeline: b.yaml, label: Encoders }
tables: [ paper_axis_errors, feature_counts, ate, rpe, kitti_drift, runtime, thesis_locations, thesis_statistics ]
repeats: 2
render: true
