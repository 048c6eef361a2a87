# Knows the static map: steers down a cost-to-go field (sim.ExpertPolicy).  The paper's CRMSE labeller and a
# reference row, not the ceiling (controller=oracle knows the movers too).
defaults:
  - /schema/controller@_here_: Baseline
  - _self_
name: expert
label: expert (knows the map)
colour: gray
drives: sim.policies.ExpertPolicy
needs_map: true  # it is made per arena: it reads the map
