# The encoder-only baseline: differential-drive dead reckoning from the wheel encoders.
name: encoder-only
description: dead reckoning from wheel encoders alone
fusion:
  plugin: dead_reckoning
  source: encoders
