# The first vertical slice: KLT corners, same-row block matching, pyramidal LK tracking with
# replacement of lost features, a RANSAC 3D-3D rigid fit, and dead reckoning that integrates the
# vision increments (falling back to the wheel encoders on frames where vision fails).
name: first-slice
description: shi_tomasi + block_matching + lk_pyramid + rigid_3d3d + dead_reckoning
detector:
  plugin: shi_tomasi
  max_features: 400
  min_distance_px: 12
stereo:
  - plugin: block_matching
    max_disparity_px: 128
tracker:
  plugin: lk_pyramid
estimator:
  plugin: rigid_3d3d
fusion:
  plugin: dead_reckoning
  source: auto
