# @package _global_
# Tables 4-5: the tuned parameters (tuned here) beside the published ones.
defaults:
  - _on_every_core
  - override /tuning: tables
task: tune
tables: [tables4_5]
figures: false  # the report draws the figures it shows
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      seed: 0
