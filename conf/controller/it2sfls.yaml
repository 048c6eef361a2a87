# The IT2-SFLS by hand: the paper's rules and Tables 2-3 bells, each input bell given a footprint of
# uncertainty (its width a * (1 -/+ fou)); Karnik-Mendel type reduction; rule 1 the goal seeker.
defaults:
  - /schema/controller@_here_: Type2Controller
  - _self_
name: it2sfls
label: IT2-SFLS
colour: darkgreen
params: initial
fou: 0.2
