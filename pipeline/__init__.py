"""The declarative pipeline: ``python -m pipeline env=walls controller=fwdo``.

Hydra config groups (conf/) typed by pipeline.config, components by their _target_, one MLflow
run per job (pipeline.tracking), tuning with cached results (pipeline.tuning),
the paper's tables from the runs (pipeline.report).  The only package that
imports fuzzy, wdo and sim together.
"""
