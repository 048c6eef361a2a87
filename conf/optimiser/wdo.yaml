# Wind Driven Optimization (Bayraktar's reference algorithm), coefficients as the paper.
# The default budget is sized for the quick start; experiments set larger ones.
name: wdo
pop_size: 10
max_iter: 8
RT: 3.0
g: 0.2
alpha: 0.4
c: 0.4
u_max: 0.3
fitness: rollout
