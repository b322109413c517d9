# The thesis's pipeline (pipelines/thesis-klt.yaml) with a stronger tracker than its KLT: the
# lk_pyramid defaults (window 21, a 1 px forward-backward check, flow started where the odometry
# puts the previous 3D point, min displacement 0.01 px, 3 pyramid levels, no residue check).
# Everything else is the thesis's.
name: thesis-klt-strong
description: shi_tomasi (KLT) + epipolar_predicted + lk_pyramid (strong) + mean_shift + dead_reckoning
detector:
  plugin: shi_tomasi
  max_features: 25
  min_distance_px: 20
  window_px: 7
  min_eigenvalue: 1
stereo:
  - plugin: epipolar_predicted
    max_epipolar_dist_px: 20
tracker:
  plugin: lk_pyramid  # the plugin's defaults: the stronger tracker
estimator:
  plugin: mean_shift
  outlier_gate_m: 0.40
fusion:
  plugin: dead_reckoning
  source: auto
  planar: true  # the thesis's robot drives on a flat lab floor: a planar model, labelled as such
