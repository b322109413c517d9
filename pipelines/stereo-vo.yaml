# Vision-only stereo visual odometry (issue #16): one FAST pass on the left image, bucketed over
# an 8x3 grid (spread features, as libviso2's bucketing), pyramidal LK tracking from the
# constant-velocity prediction (one pyramid level above the image, 11 px window: the prediction
# leaves a few pixels to search), block-matching stereo along the row with sub-pixel disparity,
# and the sliding_window_ba estimator: 3-point RANSAC on stereo reprojection error, a robust
# motion-only refit, then a local bundle adjustment of the last 5 frames and their landmarks.
# It needs no wheel odometry; with encoders the host's odometry prior replaces the
# constant-velocity one (dead_reckoning integrates the vision estimates, encoders only where
# vision fails).
#
# KITTI 06 clip, 51 frames, vision only, against poses/06.txt: see docs/stereo-vo.md.
name: stereo-vo
description: fast (bucketed) + block_matching + lk_pyramid + sliding_window_ba + dead_reckoning
detector:
  plugin: fast
  n_features: 600
  grid_cols: 8
  grid_rows: 3
  candidate_factor: 3
  threshold: 15
stereo:
  - plugin: block_matching
tracker:
  plugin: lk_pyramid
  window_px: 11
  max_level: 1
  # A turn that starts under the constant-velocity prior (synthetic rough-road, 3 degrees a
  # frame: 36 px off) loses most tracks at one level: then track again with 3 more levels.
  retry_below_fraction: 0.3
  retry_extra_levels: 3
estimator:
  plugin: sliding_window_ba
  window_frames: 5
  ba_iterations: 3  # 5 gave the same accuracy (KITTI 06 ATE 0.0409 against 0.0394 m) for more time
fusion:
  plugin: dead_reckoning
  source: auto
