# asymmetric-planar-paper: the asymmetric planar game at a budget that can decide the paper's claims:
# 8 training seeds per method (a paired sign-flip test over n seeds cannot go below p = 2^-n,
# so 3 seeds never reach 0.05), 4x the stage-2 iterations of asymmetric-planar.yaml, sampled
# tournament actions (with mean actions nearly every cell had one winner in all its games)
# and a trained best response against every pool member. Everything else equals
# asymmetric-planar.yaml, whose stage 1 it shares (the same synthesis section).
# s2c experiment --config assets/experiments/asymmetric-planar-paper.yaml --out runs/asymmetric-planar-paper
# Every key has a default in code (s2c config show prints them all); this file lists the sections the experiment reads.
# the touchdown game: field, lines, spawns, rules
game:
  variant: asymmetric                     # which touchdown game (symmetric | asymmetric)
  field_length: 5.2                       # field length along x (m) [0.5, 100]
  field_width: 3                          # field width along y (m) [0.5, 100]
  episode_s: 10                           # episode time limit (s) [0.02, 3600]
  control_dt: 0.02                        # control period (s), one referee step each [0.001, 1]
  max_tilt_deg: 70                        # a player fell when its tilt exceeds this (deg) [1, 180]
  min_height: 0.1                         # a player fell when its trunk is below this (m) [0, 10]
  ema_halflife_s: 0.12                    # closing-speed EMA half-life (s) [0.001, 100]
  touchdown_reward: 1                     # sparse reward for a touchdown [0, 1000]
  rho: 1                                  # absorbing reward when the opponent violates safety [0, 1000]
  # symmetric game layout
  symmetric:
    center_x: 0                           # field centre x (m) [-50, 50]
    line_x: 1.9                           # touchdown lines at center_x +- line_x (m) [0.1, 50]
    spawn_x: 1.4                          # players spawn at center_x -+ spawn_x (m) [0, 50]
    spawn_y: 0                            # spawn y of both players (m) [-50, 50]
  # asymmetric game layout (player 0 attacks)
  asymmetric:
    center_x: 0.2                         # field centre x (m) [-50, 50]
    target_x: 1.9                         # attacker scores when its base x > target_x (m) [-50, 50]
    attacker_spawn: [-1.4, 0, 0]          # attacker (player 0) spawn [x, y, yaw]
    defender_spawn: [0.75, 0, 3.14159265358979]  # defender (player 1) spawn [x, y, yaw]
# MuJoCo simulation: robots, physics, randomization
sim:
  physics_dt: 0.005                       # MuJoCo timestep (s) [1e-04, 0.1]
  substeps: 4                             # physics steps per control step [1, 100]
  player0: planar                         # robot model of player 0 (attacker if asymmetric) (go2 | planar | human)
  player1: planar                         # robot model of player 1 (defender if asymmetric) (go2 | planar | human)
  # observation constants
  obs:
    wall_clamp: 1.5                       # wall margins clamped above at this (m) [0.1, 100]
    opponent_dmax: 3                      # opponent distance clamped above (m) [0.1, 100]
    filter_sense_range: 1.5               # filter observation blanks the opponent beyond this distance (m) [0, 100]
  # domain randomization
  randomization:
    enabled: true                         # draw new physics parameters every episode
    friction: [0.6, 1.25]                 # friction scale range [lo, hi]
    mass: [0.9, 1.2]                      # trunk mass scale range [lo, hi]
    kp: [0.85, 1.15]                      # PD stiffness scale range [lo, hi]
    kd: [0.8, 1.2]                        # PD damping scale range [lo, hi]
    max_latency_substeps: 2               # action latency drawn uniformly in [0, this] physics substeps [0, 100]
    spawn_xy: 0.15                        # spawn position jitter, uniform +- (m) [0, 5]
    spawn_yaw: 0.3                        # spawn heading jitter, uniform +- (rad) [0, 3.2]
  # robot model parameters
  robots:
    # Go2-class quadruped (12 joints, PD control)
    go2:
      kp: [20, 20, 40]                    # PD stiffness [hip, thigh, calf] (N m/rad)
      kd: [0.5, 0.5, 1]                   # PD damping [hip, thigh, calf] (N m s/rad)
      hip_default: 0.1                    # default abduction, left legs + (rad) [-1, 1]
      front_thigh_default: 0.8            # default front thigh (rad) [-1.5, 3.4]
      rear_thigh_default: 1               # default rear thigh (rad) [-0.5, 4.5]
      calf_default: -1.5                  # default calf (rad) [-2.7, -0.84]
      increment_scale: 0.5                # joint increment per unit action (rad) [0, 5]
      max_step: 0.5                       # largest joint increment per control step (rad) [0, 5]
      smoothing: 0.3                      # target smoothing toward the new target [0.01, 1]
      soft_limit: 0.95                    # fraction of the joint ranges targets may use [0.1, 1]
      stand_height: 0.3                   # reference standing trunk height (m) [0.1, 1]
    # planar rigid-body stand-in (velocity commands)
    planar:
      max_forward: 2                      # top forward speed (m/s) [0.01, 20]
      max_backward: 1                     # top backward speed (m/s) [0, 20]
      max_lateral: 1                      # top sideways speed (m/s) [0, 20]
      max_yaw_rate: 3                     # top turning rate (rad/s) [0.01, 50]
      max_accel: 4                        # planar acceleration limit (m/s^2) [0.01, 100]
      max_yaw_accel: 12                   # yaw acceleration limit (rad/s^2) [0.01, 500]
      track_tau: 0.05                     # velocity tracking time constant (s) [0.005, 5]
    # human opponent (planar body, human limits)
    human:
      max_speed: 3                        # top running speed (m/s) [0.1, 15]
      max_accel: 6                        # acceleration limit (m/s^2) [0.1, 50]
      radius: 0.25                        # footprint disc radius (m) [0.05, 1]
      track_tau: 0.08                     # velocity tracking time constant (s) [0.005, 5]
      max_yaw_rate: 6                     # heading turn rate (rad/s) [0.1, 50]
# stage 1: robust safety filter synthesis (adversarial SAC)
synthesis:
  ego: 0                                  # seat whose filter is synthesized [0, 1]
  opponent_model: ""                      # robot model the adversary moves (empty: the other seat's)
  push_force: 0                           # largest adversarial push on the ego (N), 0: none [0, 10000]
  closing_weight: 10                      # coupled margin: hull distance + w max(0, closing_opp - closing_ego) (s) [0, 1000]
  episode_s: 6                            # safety-game horizon before truncation (s) [0.1, 3600]
  spawn_margin: 0.3                       # sampled start states keep this far inside (m) [0, 10]
  spawn_speed: 1.5                        # largest sampled start speed (m/s) [0, 20]
  env_steps: 600000                       # environment steps in all [1, 1099511627776]
  num_envs: 32                            # parallel games [1, 1048576]
  warmup_steps: 3000                      # random actions before learning [0, 1073741824]
  updates_per_step: 4                     # gradient steps per vector-env step [1, 1000]
  batch: 256                              # minibatch size [1, 1048576]
  replay: 200000                          # replay buffer capacity [1, 4294967296]
  lr: 3e-04                               # Adam learning rate of all networks [0, 1]
  tau: 0.01                               # Polyak factor of the target critics [0, 1]
  target_every: 2                         # gradient steps between target updates [1, 1000]
  # not the paper's 0.99 -> 0.999 -> 0.9999: at 0.9999 the avoid value is a min over ~200 s, far
  # beyond the 6 s safety episodes and this budget; the certified share fell (docs/TRAINING.md)
  gammas: [0.99, 0.995]                   # discounts of the avoid backup, in order
  gamma_at: [0, 0.5]                      # fraction of training at which each discount starts
  init_alpha: 0.02                        # initial temperatures [1e-06, 100]
  alpha_floor: 0.001                      # smallest temperature [0, 100]
  critic_hidden: [128, 128]               # safety critic hidden widths
  actor_hidden: [64, 64, 64]              # fallback and adversary hidden widths
  activation: elu                         # hidden activation (elu | tanh | relu | sin)
  eval_every: 25000                       # environment steps between evaluations [1, 1073741824]
  eval_states: 200                        # fixed start states of every evaluation [1, 1048576]
  eval_horizon_s: 3                       # evaluation rollout length (s) [0.02, 3600]
  leaderboard: 4                          # adversary snapshots kept [0, 1000]
  leaderboard_prob: 0.3                   # share of games against a leaderboard adversary [0, 1]
  leaderboard_beta: 3                     # sampling weight exp(-beta * safe rate) [0, 100]
  scripted: [ram, herd]                   # scripted attackers in every evaluation (strategy names)
  patience: 0                             # stop after this many evaluations without progress (0: never) [0, 1048576]
  threads: 0                              # worker threads (0: one per core) [0, 1024]
  seed: 1                                 # random seed [0, 4611686018427387904]
# the deployed safety filter (stage 2, tournament, console)
filter:
  kind: qcbf                              # which safety filter (identity | shield | latched | qcbf)
  kappa: 0.9                              # Q-CBF: certify Q^(x,u) >= kappa * V(x) [0, 1]
  eta: 0.2                                # Q-CBF: gradient step length [1e-04, 2]
  steps: 25                               # Q-CBF: gradient steps N [0, 1000]
  bisections: 12                          # Q-CBF: bisections M toward the proposal [0, 100]
  epsilon: 0.3                            # shield: pass when Q^(x,u) > epsilon; qcbf: certify Q^(x,u) >= max(kappa V, epsilon) [-10, 10]
  latch_window: 5                         # latched shield: median window (steps) [1, 100]
  latch_margin: 0.15                      # latched shield: hysteresis margin [0, 10]
  release_speed: 0.4                      # latched shield: release below this speed (m/s) [0, 10]
# stage 2: IPPO task policies and safe-RL baselines
train:
  method: s2c                             # training method (s2c | et | nom | cpo | lag)
  seed: 1                                 # random seed of the run [0, 4611686018427387904]
  players: [learn, learn]                 # per seat: learn, or a scripted strategy (e.g. intercept)
  checkpoint_every: 10                    # iterations between snapshots [1, 1048576]
  filter: ""                              # stage-1 filter folder used by method s2c
  # PPO / IPPO hyper-parameters
  ppo:
    num_envs: 64                          # parallel games [1, 1048576]
    rollout_steps: 64                     # control steps per game per iteration [1, 1e+05]
    iterations: 600                       # policy iterations [1, 1099511627776]
    epochs: 8                             # passes over each rollout [1, 1000]
    minibatches: 4                        # minibatches per epoch [1, 1048576]
    lr: 0.001                             # Adam learning rate [0, 1]
    anneal_lr: true                       # anneal the learning rate linearly to 0
    gamma: 0.99                           # discount factor [0, 1]
    gae_lambda: 0.95                      # GAE lambda [0, 1]
    clip: 0.2                             # PPO ratio clip [0, 10]
    clip_value: true                      # clipped value loss
    ent_coef: 0                           # entropy bonus coefficient [0, 10]
    vf_coef: 0.5                          # value loss coefficient [0, 100]
    max_grad_norm: 0.5                    # global gradient norm clip [0, 1e+06]
    adam_eps: 1e-05                       # Adam epsilon [1e-12, 1]
    target_kl: 0                          # early stop above this approximate KL (0: off) [0, 10]
    hidden: [64, 64]                      # hidden layer widths of actor and critic
    activation: tanh                      # hidden activation (elu | tanh | relu | sin)
    init_log_std: -0.5                    # initial action log standard deviation [-10, 5]
    obs_norm_eps: 0.01                    # added to the running variance before normalizing (limits the gain of near-constant inputs) [0, 10]
    norm_reward: true                     # divide rewards by the running std of the discounted return (CleanRL's NormalizeReward); costs are never scaled, budgets keep their units
    stagger_starts: true                  # start each game's first episode at a random time, so games do not stay in lockstep
    threads: 0                            # worker threads (0: one per core) [0, 1024]
  # opponent pool (fictitious self-play with PFSP)
  pool:
    prob: 0.35                            # share of games against a pool opponent [0, 1]
    add_every: 10                         # iterations between pool snapshots [1, 1048576]
    max_size: 32                          # pool members kept per seat [1, 1e+05]
    prior: 2                              # pseudo-games at 50% in each member's win estimate [0, 1e+06]
    sampling: pfsp                        # how pool opponents are drawn: PFSP toward a 50% win rate, or uniformly (an ablation) (pfsp | uniform)
  # dense locomotion shaping, annealed
  shaping:
    coef: 2                               # dense reward per metre gained on the opponent toward the line [0, 100]
    hold: 0.2                             # full shaping until this fraction of training [0, 1]
    end: 0.4                              # shaping reaches zero at this fraction of training [0, 1]
  # checkpoint selection against a fixed reference set
  select:
    games: 4                              # evaluation games per (candidate, reference); 0: select by the training self-play payoff [0, 1048576]
    snapshots: 2                          # the other seat's snapshots (evenly spaced, the last included) in the reference set [0, 1048576]
    scripted: [default]                   # scripted strategies in the reference set ('default': the other seat's default)
    deterministic: true                   # candidates and references play their mean actions
  # safe-RL baseline settings
  methods:
    # reward penalty
    nom:
      penalty: 1                          # reward penalty per violation step [0, 1e+06]
    # PPO-Lagrangian
    lag:
      budget: 1                           # allowed violation steps per episode [0, 1e+06]
      lr: 0.05                            # multiplier learning rate (gradient ascent) [0, 100]
      init: 0                             # initial multiplier [0, 1e+06]
      max: 100                            # largest multiplier [0, 1e+09]
    # constrained policy optimization
    cpo:
      budget: 1                           # allowed violation steps per episode [0, 1e+06]
      target_kl: 0.01                     # trust region (KL) size [1e-06, 10]
      damping: 0.1                        # Fisher-vector product damping [0, 100]
      cg_iters: 15                        # conjugate gradient iterations [1, 1000]
      backtrack: 0.8                      # line search step factor [0.01, 0.99]
      backtrack_iters: 15                 # line search tries [1, 1000]
# the paper's experiment: methods, seeds, tournament, report
experiment:
  title: S2C asymmetric planar touchdown, paper budget (8 seeds, 4x stage 2; about 50 minutes on 2 cores)  # report title
  variants: [asymmetric]                  # games to run (the game section's layouts) (symmetric | asymmetric)
  methods: [s2c, et, nom, cpo, lag]       # methods trained in stage 2 (s2c | et | nom | cpo | lag)
  filtered: [et, nom, cpo, lag]           # baselines also deployed behind the S2C filter (the dagger variants) (et | nom | cpo | lag)
  seeds: [1, 2, 3, 4, 5, 6, 7, 8]         # training seeds of every method
  games_per_cell: 8                       # tournament games per (pair, seat) [1, 1048576]
  tournament_seed: 7                      # seed of the start states [0, 4611686018427387904]
  tournament_actions: sampled             # tournament actions: each policy's mean, or a sample from its Gaussian (seeded per game) (mean | sampled)
  start_jitter: 0                         # extra tournament spawn jitter, uniform +- (m in x and y, rad in yaw), on top of sim.randomization [0, 5]
  parallel_games: 32                      # tournament games simulated at once [1, 65536]
  bootstrap: 500                          # Elo bootstrap replicates [0, 1048576]
  figures: true                           # write PNG figures (gnuplot)
  render: true                            # render one S2C tournament game to MP4
  deploy: true                            # write a console deploy folder per game
  transfer: []                            # robot models the trained policies are also evaluated on, against scripted opponents (each must run what sim.player0 trains, e.g. go2walk for planar); [] none (go2 | go2walk | planar | human)
  transfer_games: 16                      # transfer games per (player, seat, body) [1, 1048576]
  unseen: [rush, feint, zigzag, hug, ram, herd, wander]  # scripted strategies every trained policy also plays, each seat, outside the Elo pool (the unseen-opponent table; the opponent's robot model must follow velocities: planar or human); [] none
  unseen_games: 8                         # unseen-opponent games per (player, seat, strategy) [1, 1048576]
  exploit_budget: 100                     # training iterations of a best response per (method, seed) and seat, after the tournament; 0 off [0, 1099511627776] (a paper run: about a quarter of train.ppo.iterations, e.g. 250-500)
  exploit_games: 100                      # evaluation games per best response and seat [1, 1048576] (a paper run: 200)
  exploit_method: et                      # the best responses' training method (et: plain PPO on the game itself) (s2c | et | nom | cpo | lag)
  ablations: []  # S2C ablations, each trained per seed and played against the main pool (no_pool | uniform_pool | shield | kappa=X | hull_margin); [] none (the paper's set: 6 more S2C runs per seed)
  jobs: 2                                 # stage-2 runs and best responses trained at once in one process, each on train.ppo.threads threads (the results do not depend on it; under mpirun each rank trains one at a time) [1, 1024]: two runs of 64 games fill 2 cores better than one, about 10 % (docs/BENCHMARKS.md, "experiment.jobs")
