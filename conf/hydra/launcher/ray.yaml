# @package hydra.launcher
# A sweep on a Ray cluster: `python -m pipeline -m ... hydra/launcher=ray`.
# Needs the Ray plugin: pip install -e ".[cluster]".  address: auto joins the running cluster
# (start one with `ray start --head`); null starts a local one.
_target_: hydra_plugins.hydra_ray_launcher.ray_launcher.RayLauncher
ray:
  init:
    address: auto
  remote:
    num_cpus: 2
