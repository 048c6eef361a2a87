# Knows the static map: steers down a cost-to-go field (sim.ExpertPolicy).  A reference row.
defaults:
  - /schema/controller@_here_: ExpertController
  - _self_
name: expert
label: expert (knows the map)
colour: gray
