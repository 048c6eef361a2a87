# @package hydra.launcher
# A sweep on a SLURM cluster: `python -m pipeline -m ... hydra/launcher=slurm`.
# Needs the submitit plugin: pip install -e ".[cluster]".  Adjust partition, time and memory
# to your cluster (hydra.launcher.partition=...).  Local parallel runs: hydra/launcher=joblib.
_target_: hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
timeout_min: 60
cpus_per_task: 2
tasks_per_node: 1
nodes: 1
mem_gb: 4
name: ${hydra.job.name}
partition: null
array_parallelism: 64
