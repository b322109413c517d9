# Kim & Kim, feature-map stereo EKF: Tables 1 and 2. Encoders alone, feature matching, and the
# proposed block-matching recovery of unmatched features, over the five straight runs (the
# synthetic `straight` scenario's seeds 1..5 stand for the paper's five experiments).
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
tables: [ paper_axis_errors, feature_counts, ate, rpe, runtime ]
repeats: 1
render: true
