# The thesis: 25 KLT features (its KLT parameter table), stereo matching of left to right
# features by epipolar distance (20 px) and the disparity predicted from odometry (tracked
# features: their previous 3D point moved by the odometry; new ones: the scene depth, 7 m at the
# start as the thesis's robot stood about 7 m from the wall, reduced by the distance the odometry
# moved), KLT tracking into the next left image with the thesis's KLT parameters (window 7, 10
# iterations, min displacement 0.1 px, max residue 10, search range 15 px, min eigenvalue 1 in
# KLT's units; no forward-backward check, flow started at the previous position) and replacement
# of lost features, and the robot shift as the mean of the per-feature 3D shifts after a 40 cm
# outlier gate. Frames where too few features are tracked fall back to the odometry.
# pipelines/thesis-klt-strong.yaml is the same with a stronger tracker.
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
  window_px: 7             # window_size
  max_iterations: 10       # max_iterations
  epsilon_px: 0.1          # min_displacement
  max_residue: 10          # max_residue
  search_range_px: 15      # search_range: 2 pyramid levels 4x apart, as KLT derives them
  min_eigenvalue: 2.0e-5   # min_eigenvalue 1 = 1 / (49 * 1024) in OpenCV's units at 7x7
  fb_max_px: 0             # KLT has no forward-backward check
  use_prior: false         # KLT starts from the previous position
estimator:
  plugin: mean_shift
  outlier_gate_m: 0.40
fusion:
  plugin: dead_reckoning
  source: auto
  planar: true  # the thesis's robot drives on a flat lab floor: a planar model, labelled as such
