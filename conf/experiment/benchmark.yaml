# @package _global_
# Beyond the paper: the navigation benchmark, every controller on every level's 200 held-out arenas
# (kinematic, batched); the first 20 of each also under PyBullet with the khepera_real profile.  The
# report's leaderboard gives, per level and controller, success with its 95 % interval, collisions,
# the outcome classes, SPL, path / optimal and time on successes, smoothness, and the physics check.
defaults:
  - _on_every_core
  - override /tuning: tables
  - override /sim: kinematic
task: suite
tables: [benchmark]
suite:
  benchmark: true
  count: 200
  physics: 20
figures: false  # the report draws the figures it shows
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      controller: t1sfls,fwdo,fwdo_paper,faisal2013,cherroun2013,dwa,apf,bug2,tangentbug,straight,expert,oracle,fusion,fusion_wdo,fusion_wdo_no_goal,fusion_wdo_no_following,fusion_wdo_no_memory,fusion_wdo_no_map,mlp_wdo
      suite.level: sparse,dense,cluttered,trap,moving,narrow,office,crowd
