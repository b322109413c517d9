# The thesis: 25 KLT features (its KLT parameter table), stereo matching of left to right
# features by epipolar distance (20 px) and the disparity predicted from odometry, KLT tracking
# into the next left image with replacement of lost features, and the robot shift as the mean of
# the per-feature 3D shifts after a 40 cm outlier gate. Frames where too few features are tracked
# fall back to the odometry.
name: thesis-klt
description: shi_tomasi (KLT) + epipolar_predicted + lk_pyramid + mean_shift + dead_reckoning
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
  plugin: lk_pyramid
estimator:
  plugin: mean_shift
  outlier_gate_m: 0.40
fusion:
  plugin: dead_reckoning
  source: auto
  planar: true  # the thesis's robot drives on a flat lab floor: a planar model, labelled as such
