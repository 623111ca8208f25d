# The default: a short run that finishes within 5 minutes on a 2-core CPU (about 4.5 min for Proposed, README).
defaults:
  - /schema/trainer@_here_   # types and allowed values: uavmarl/schema/
  - _self_

name: quick
max_minutes: null              # a wall-clock budget (minutes of the training loop, evaluations included); null: none
episodes: ${untimed:${.max_minutes},8192}  # training episodes in all (num_envs per iteration); none when max_minutes is given
updates_per_batch: 32          # gradient steps per collected batch of num_envs episodes
batch_size: 256                # transitions per gradient step
buffer_size: 100000            # transitions kept in the replay buffer
priority_alpha: 0.0            # prioritized replay: P(i) ~ (|TD error| + 1e-6)^alpha; 0 = uniform (TorchRL's RandomSampler)
priority_beta: 0.4             # importance weights (N P(i))^-beta, normalised to max 1, on the TD terms
warmup_episodes: 128           # collect this many episodes before the first update
eval_every: 8                  # iterations between greedy evaluations
eval_envs: 64                  # worlds in a greedy evaluation
final_eval_envs: 100           # held-out worlds of the greedy evaluation after training (0: none); logged as final/*
final_eval_seed: 987654321     # their seed: the same worlds for every run and seed
checkpoint_every: 16           # iterations between checkpoints
checkpoint_buffer: true        # false: no replay buffer in the checkpoint (about 55-70 MB less per run; a resume refills it and is not exact)
num_threads: auto              # torch intra-op threads: auto = usable cores / parallel runs of the launcher (1 when the load says the cores are taken), or an int
compile: false                 # torch.compile the loss (forward + backward); no faster on a 2-core CPU (docs/benchmarks.md)
precision: fp32                # fp32 | bf16: the networks' forward passes (collection, loss, evaluation) under bfloat16 autocast; weights and Adam stay float32
progress: true
