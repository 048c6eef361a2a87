# A budget sized for the quick start: 10 candidates x 9 populations, one seed, training on the
# two paper-scale arenas and two generated sparse ones from two jittered starts each.
pop_size: 10
max_iter: 8
seeds: [0]
fitness: rollout
