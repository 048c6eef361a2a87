# Knows the static map: steers down a cost-to-go field (sim.ExpertPolicy).  A reference row.
name: expert
label: expert (knows the map)
colour: gray
