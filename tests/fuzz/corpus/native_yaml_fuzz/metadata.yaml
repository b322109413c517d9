generator: "stereobench-synthetic"
name: "straight-seed1"
seed: "1"
odometry_simulated: "true"
parameters:
  width: "640"
  noise_px: "0.5"
