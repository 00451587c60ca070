# tests/mpi: the smallest stage-1 run with every shared quantity (the
# observation normalizer, the replay buffer, the leaderboard's games and its
# ratchet, two discounts): 8 games in 2 shards, 3 evaluations. Seconds.
game:
  field_length: 3.2
  field_width: 2
  episode_s: 2
  symmetric:
    line_x: 0.9
    spawn_x: 0.7
synthesis:
  episode_s: 1.5
  env_steps: 2400
  num_envs: 8
  warmup_steps: 400
  updates_per_step: 2
  batch: 32
  replay: 1000
  gammas: [0.99, 0.995]
  gamma_at: [0, 0.5]
  critic_hidden: [16, 16]
  actor_hidden: [16, 16]
  eval_every: 800
  eval_states: 12
  eval_horizon_s: 0.5
  leaderboard: 2
  leaderboard_prob: 0.5
  scripted: [ram]
  threads: 1
  shards: 2
