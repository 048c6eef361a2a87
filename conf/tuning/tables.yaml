# The budget the paper's tables use: 3 seeds, the winner picked on a validation pool, training on
# the two paper-scale arenas plus 15 generated ones (10 sparse, 5 dense).
# Measured here: with 4 + 2 generated arenas from 2 starts each, the tuned controller lost
# 20 points of success on the held-out sparse suite (overfitting); with 10 + 5 it held.
pop_size: 12
max_iter: 15
seeds: [0, 10, 20]  # offsets to the job's seed
fitness: rollout
training:
  arenas: [walls, obstacles]
  sparse: 10
  dense: 5
  starts_per_arena: 1
  jitter_cm: 5.0
  jitter_deg: 15.0
  max_time_s: 40.0
  validation_sparse: 6
  validation_dense: 3
