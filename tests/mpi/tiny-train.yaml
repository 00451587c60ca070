# tests/mpi: the smallest stage-2 run with every merged quantity (observation
# and reward normalizers, the opponent pool's win table, a cost critic): method
# lag, 8 games in 2 shards, a pool snapshot every iteration. Seconds.
game:
  field_length: 3.2
  field_width: 2
  episode_s: 2
  symmetric:
    line_x: 0.9
    spawn_x: 0.7
train:
  method: lag
  checkpoint_every: 2
  ppo:
    num_envs: 8
    rollout_steps: 32
    iterations: 4
    epochs: 2
    minibatches: 3
    hidden: [16, 16]
    threads: 1
    shards: 2
  pool:
    add_every: 1
    prob: 0.5
  select:
    games: 1
