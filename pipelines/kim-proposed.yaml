# Kim & Kim, proposed method: as kim-feature-matching, but every feature the descriptor matcher
# leaves unmatched is recovered by block matching along the same row of the right image, so that
# all extracted features enter the 3D feature map.
name: kim-proposed
description: orb + [row_descriptor, block_matching] + icp_map + ekf
detector:
  plugin: orb
  n_features: 1500
stereo:
  - plugin: row_descriptor
    search: global  # the paper: match by descriptor, then keep the pairs on the same row
    max_row_diff_px: 1.0
    ratio: 0.8
  - plugin: block_matching
    window_px: 11
    max_disparity_px: 128
    cost: sad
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
