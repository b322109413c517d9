name: all-stages
description: "every stage, lists and scalars"
detector: { plugin: orb, n_features: 1500, scale_factor: 1.2, score_type: fast }
stereo:
  - { plugin: row_descriptor, max_row_diff_px: 1.0 }
  - { plugin: block_matching, window_px: 11, cost: census, subpixel: false }
tracker: { plugin: descriptor, max_distance: 64 }
estimator: rigid_3d3d
fusion: { plugin: ekf, vision_sigma_m: 0.05, label: 'a "quoted" label', model: ackermann }
