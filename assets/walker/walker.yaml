# `s2c walker train --config assets/walker/walker.yaml --out DIR`: PPO on the
# go2walk robot's learned residual (training/walker/trainer.h). Every key not
# set here has the default `s2c walker train` prints in DIR/config.yaml.
sim:
  randomization:
    enabled: true          # the go2's friction, payload, PD gains and latency draws
walker:
  seed: 1
  episode_s: 20
  checkpoint_every: 50
  commands:
    segment_s: [2.0, 5.0]
    p_zero: 0.15
    p_top: 0.3
  pushes:
    enabled: true
    every_s: [2.0, 5.0]
    force: [20.0, 70.0]
    duration_s: 0.1
  reward:
    sigma: 0.25
    lin: 1.0
    yaw: 0.5
    residual: 0.05
    rate: 0.05
    tilt: 1.0
    fall: 10.0
ppo:
  num_envs: 32
  rollout_steps: 128
  iterations: 2000
  epochs: 5
  minibatches: 4
  lr: 0.0003
  gamma: 0.99
  gae_lambda: 0.95
  hidden: [128, 128]
  init_log_std: -1.5
