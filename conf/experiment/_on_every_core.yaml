# @package _global_
# What every experiment shares: its jobs side by side on this machine, one per core (the joblib
# launcher; its n_jobs defaults to every core), each job's rollouts on one thread, so jobs x
# threads never exceed the cores.  One job at a time instead: hydra/launcher=basic threads=null.
defaults:
  - override /hydra/launcher: joblib
threads: 1
