# Kim & Kim, "feature matching" variant: ORB features in both rectified images, matched by
# descriptor on the same row (disparity = x_left - x_right, depth = b f / d); the frame's 3D
# feature map is registered by ICP against the map of frames 0..t-1 and fused with the wheel
# encoders in an EKF. Features that find no descriptor match are dropped.
name: kim-feature-matching
description: orb + row_descriptor + icp_map + ekf
detector:
  plugin: orb
  n_features: 1500
stereo:
  - plugin: row_descriptor
    search: global  # the paper: match by descriptor, then keep the pairs on the same row
    max_row_diff_px: 1.0
    ratio: 0.8
estimator:
  plugin: icp_map
  max_correspondence_m: 0.5
fusion:
  plugin: ekf
  # The EKF's vision noise matched to what ICP of these sparse points achieves: per-frame
  # translation error (RPE, ICP alone) 2 cm on the synthetic runs, 8 cm on KITTI 06. With the
  # plugin's 0.02 m the filter trusted ICP's translation as much as the encoders', gated a third
  # of the KITTI estimates and ended above the encoders there (0.203 against 0.112 m).
  vision_sigma_m: 0.08
