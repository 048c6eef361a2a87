# pymoo's DE at the same budget as WDO (pop_size x (max_iter + 1) evaluations per seed),
# its population seeded with the untuned controller too.
name: de
pop_size: 10
max_iter: 8
fitness: rollout
