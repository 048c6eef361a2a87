# Fuzzy-WDO with the paper's published tuned parameters (Tables 4-5), untouched.
defaults:
  - /schema/controller@_here_: FuzzyController
  - _self_
name: fwdo_paper
label: Fuzzy-WDO (published)
colour: darkred
params: published
