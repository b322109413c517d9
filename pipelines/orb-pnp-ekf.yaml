# A modern baseline: ORB features, same-row descriptor stereo with block-matching fallback,
# descriptor tracking with the odometry prior, PnP + RANSAC refined by a Ceres motion-only
# optimisation with a robust loss, fused with the encoders in an EKF.
name: orb-pnp-ekf
description: orb + [row_descriptor, block_matching] + descriptor + pnp_ransac + ekf
detector:
  plugin: orb
  n_features: 1000
  grid_cols: 4
  grid_rows: 3
  # Candidates per kept feature for the grid: 3 instead of the plugin's 10 made detection 1.55x
  # faster on KITTI 06 (34.0 -> 21.9 ms per stereo pair, one run each on a loaded machine) and
  # ATE 0.187 -> 0.157 m.
  candidate_factor: 3
stereo:
  - plugin: row_descriptor
    search: row  # band-restricted: more pairs than the paper's match-then-filter
  - plugin: block_matching
tracker:
  plugin: descriptor
estimator:
  plugin: pnp_ransac
fusion:
  plugin: ekf
