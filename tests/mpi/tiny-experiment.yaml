# tests/mpi: the smallest experiment that still has every distributed stage
# (stage 1, two stage-2 runs, a three-player tournament, the report): seconds.
# The rest of the keys keep their defaults (the planar symmetric game).
synthesis:
  env_steps: 1500
  num_envs: 8
  warmup_steps: 400
  updates_per_step: 1
  batch: 64
  replay: 4000
  critic_hidden: [32, 32]
  actor_hidden: [32, 32]
  eval_every: 1500
  eval_states: 8
  eval_horizon_s: 1
  threads: 1
train:
  checkpoint_every: 1
  ppo:
    num_envs: 16
    rollout_steps: 64
    iterations: 12
    lr: 0.005
    epochs: 2
    minibatches: 2
    hidden: [32, 32]
    threads: 1
  pool:
    add_every: 1
  select:
    games: 1
experiment:
  title: "tests/mpi tiny experiment"
  methods: [s2c, et]
  filtered: [et]
  seeds: [1]
  games_per_cell: 4
  parallel_games: 2
  bootstrap: 20
  figures: false
  render: false
  deploy: false
game:
  # A small field and close lines: even barely trained players score and
  # fault, so the tournament's outcomes and ratings are not all draws.
  field_length: 3.2
  field_width: 2
  episode_s: 4
  symmetric:
    line_x: 0.9
    spawn_x: 0.7
