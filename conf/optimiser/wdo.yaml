# Wind Driven Optimization (Bayraktar's reference algorithm); coefficients default to the
# reference's (wdo.WDOSettings): RT 3, g 0.2, alpha 0.4, c 0.4, u_max 0.3 (the paper's).
defaults:
  - /schema/optimiser@_here_: WDO
  - _self_
name: wdo
