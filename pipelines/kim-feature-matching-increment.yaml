# Kim & Kim, "feature matching" variant with today's relative-increment EKF (the stronger
# variant beside kim-feature-matching, which is the paper's absolute measurement model): as
# kim-feature-matching, but ICP chains its own poses and the EKF fuses the relative motion.
name: kim-feature-matching-increment
description: orb + row_descriptor + icp_map + ekf (increment)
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
estimator:
  plugin: icp_map
  max_correspondence_m: 0.5
fusion:
  plugin: ekf
  # Today's measurement: the relative motion since the previous frame (stochastic cloning).
  # The EKF's vision noise matched to what ICP of these sparse points achieves: per-frame
  # translation error (RPE, ICP alone) 2 cm on the synthetic runs, 8 cm on KITTI 06. With the
  # plugin's 0.02 m the filter trusted ICP's translation as much as the encoders', gated a third
  # of the KITTI estimates and ended above the encoders there (0.203 against 0.112 m).
  vision_model: increment
  vision_sigma_m: 0.08
