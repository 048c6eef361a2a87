# WDO with the budget the paper's tables use: 3 seeds, the winner picked on a validation pool,
# training on the two paper-scale arenas plus generated ones from jittered starts.
name: wdo
pop_size: 12
max_iter: 15
seeds: [0, 1, 2]
fitness: rollout
training:
  arenas: [walls, obstacles]
  sparse: 4
  dense: 2
  starts_per_arena: 2
  jitter_cm: 5.0
  jitter_deg: 15.0
  max_time_s: 40.0
  validation_sparse: 6
  validation_dense: 3
