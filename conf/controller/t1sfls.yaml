# The untuned T1-SFLS: Tables 2-3 parameters, the paper's 8 rules, rule 1 as the goal seeker.
defaults:
  - /schema/controller@_here_: FuzzyController
  - _self_
name: t1sfls
label: T1-SFLS
colour: green
params: initial
