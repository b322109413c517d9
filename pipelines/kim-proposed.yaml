# Kim & Kim, proposed method, as the paper ran it: as kim-feature-matching, but every feature
# the descriptor matcher leaves unmatched is recovered by block matching along the same row of
# the right image, so that all extracted features enter the 3D feature map; ICP against the map
# from the previous fused pose gives the absolute position that updates the encoders' in the EKF.
# kim-proposed-increment is the stronger variant with the EKF on the relative increment.
name: kim-proposed
description: orb + [row_descriptor, block_matching] + icp_map (anchored at the fused pose) + ekf (absolute)
detector:
  plugin: orb
  # The paper's Table 2 gives 2500-3562 points a frame for the proposed method (mean 3081 over
  # its five runs). 3200 ORB features give 2800-3100 triangulated points a frame with the
  # proposed stereo chain on the synthetic straight runs (seeds 1-5, 640x480): the paper's
  # order. (1500, before, gave about 1450.) Both kim pipelines detect the same features.
  n_features: 3200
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
  # The paper's loop: each frame is registered against the map from the previous fused pose,
  # and the result is the robot's absolute position in the map's frame.
  anchor: fused
fusion:
  plugin: ekf
  # The paper's measurement: the stereo-derived absolute position compensates the encoders'
  # ("the compensated position is updated as the position of the current frame").
  vision_model: absolute
  # Vision noise of the absolute pose against the map: 0.02 m (the plugin's default), 2.5x the
  # registration error ICP alone makes per frame on the synthetic straight run (8 mm RMS, seed
  # 1, against the generator's exact ground truth) to cover the map's own error. No longer
  # 0.08 m: that was set when ICP under-reported travel by ~21 % (quantised disparities of pairs
  # whose sub-pixel refinement failed, fixed in row_descriptor), so that translation came from
  # the encoders alone.
  vision_sigma_m: 0.02
