"""The config schemas in Hydra's ConfigStore: the root's, and each component class's with its ``_target_``."""

from __future__ import annotations

from hydra.core.config_store import ConfigStore
from omegaconf import OmegaConf, open_dict

from . import controllers, menu, optimisers, simulators
from .config import Config


def register() -> None:
    """Put the schemas in Hydra's ConfigStore (idempotent): the root's, and each component class's.

    A component class ``C`` of group ``G`` (a dataclass in ``pipeline.controllers``, ``pipeline.simulators`` or
    ``pipeline.optimisers`` deriving from that module's base) is ``/schema/G: C``; an option's file starts
    from it (``defaults: [/schema/G@_here_: C, _self_]``), so every field of the class is in the composed
    config, typed, with its default, and overridable, beside the ``_target_`` that ``config.build`` makes.
    """

    if not OmegaConf.has_resolver("menu"):  # the help template (conf/hydra/help/menu.yaml)
        OmegaConf.register_new_resolver("menu", menu.menu)
    store = ConfigStore.instance()
    store.store(name="schema", node=Config)
    for group, module, base in (
        ("controller", controllers, controllers.Controller),
        ("sim", simulators, simulators.Kinematic),
        ("optimiser", optimisers, optimisers.Optimiser),
    ):
        for cls in vars(module).values():
            if isinstance(cls, type) and issubclass(cls, base):
                node = OmegaConf.structured(cls)
                with open_dict(node):
                    node["_target_"] = f"{cls.__module__}.{cls.__qualname__}"
                store.store(group=f"schema/{group}", name=cls.__name__, node=node)
