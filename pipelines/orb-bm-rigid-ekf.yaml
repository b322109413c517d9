# The fast pipeline: single-scale ORB (FAST corners + rotated BRIEF) on the left image only,
# stereo by block matching along the row (no right-image detection), descriptor tracking with the
# odometry prior, RANSAC + Umeyama rigid motion weighted by the stereo depth noise, fused with the
# encoders in an EKF.
#
# Why these choices (KITTI 06, 51 frames, one thread, this machine): detecting on one image
# instead of two and matching by block matching halves the front-end; one pyramid level instead
# of eight cuts ORB's detect + describe from 8.4 to 2.9 ms per 1226x370 image without losing
# accuracy at 10 Hz (frame-to-frame scale changes stay small); on the same tracks, 3D-3D rigid
# motion fused by the EKF gave ATE 0.040 m, PnP (pnp_ransac) fused by the EKF 0.173 m.
name: orb-bm-rigid-ekf
description: orb (1 level, left only) + block_matching + descriptor + rigid_3d3d + ekf
detector:
  plugin: orb
  n_features: 1000
  n_levels: 1
stereo:
  - plugin: block_matching
tracker:
  plugin: descriptor
estimator:
  plugin: rigid_3d3d
fusion:
  plugin: ekf
