# Knows the static map and every mover's track in time: plans in space and time and drives the plan
# (sim.oracle.OraclePolicy).  The ceiling of every level.
defaults:
  - /schema/controller@_here_: Baseline
  - _self_
name: oracle
label: oracle (knows the map and the movers)
colour: goldenrod
drives: sim.oracle.OraclePolicy
needs_map: true  # it is made per arena: it plans on the map
