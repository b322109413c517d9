name: x
fusion: dead_reckoning
