# Robustness to wheel slip: the same straight run with sudden slip events injected into the
# encoders at increasing rates (fault injection, see README), for encoders alone and the fused
# pipelines. The ATE table then reads as error against slip rate.
name: encoder-slip
description: error as a function of injected encoder slip events
sequences:
  - { spec: "synthetic:straight?seed=1", label: "slip 0/s" }
  - { spec: "synthetic:straight?seed=1&fault.encoder_slip_rate_hz=0.5", label: "slip 0.5/s" }
  - { spec: "synthetic:straight?seed=1&fault.encoder_slip_rate_hz=1", label: "slip 1/s" }
  - { spec: "synthetic:straight?seed=1&fault.encoder_slip_rate_hz=2", label: "slip 2/s" }
variants:
  - { pipeline: ../encoder-only.yaml, label: Encoder }
  - { pipeline: ../kim-proposed.yaml, label: Kim proposed }
  - { pipeline: ../orb-pnp-ekf.yaml, label: ORB PnP EKF }
tables: [ ate, paper_axis_errors, runtime ]
repeats: 1
render: false
