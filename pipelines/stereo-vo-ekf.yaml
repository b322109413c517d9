# stereo-vo fused with the wheel encoders: the same front-end and sliding_window_ba estimator,
# whose motions enter the 6-DoF EKF (ekf) as relative-motion measurements, the encoders driving
# its prediction and the odometry prior of the tracker and estimator. Without encoders the EKF
# chains the vision increments (constant-velocity prediction), as stereo-vo does.
#
# The vision noise is fixed (use_vision_covariance: false), 5 mm and 0.5 mrad a frame: the order
# of stereo-vo's per-frame error (RPE over 1 frame 9 mm on KITTI 06, 2 cm on the synthetic
# road-bend). The estimator's own motion-only covariance ignores the landmarks' depth error and is too confident
# for the filter's gate; scaled up tenfold (covariance_scale: 10) the fused run's ATE on KITTI 06
# was 0.055 m against 0.026 m with these sigmas (both with ba_iterations: 5). The sigmas are set on
# that clip: on the synthetic road-bend, whose encoders are better per frame, the fused RPE stays
# above encoder-only's on one seed of three, and on the indoor synthetic scenes (4-8 cm a frame)
# the fused ATE is above stereo-vo's alone (see docs/stereo-vo.md).
name: stereo-vo-ekf
description: fast (bucketed) + block_matching + lk_pyramid + sliding_window_ba + ekf (wheel encoders)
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
  plugin: ekf
  use_vision_covariance: false
  vision_sigma_m: 0.005
  vision_sigma_rad: 0.0005
