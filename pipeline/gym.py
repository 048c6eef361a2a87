"""Any controller of the ``controller`` group as a Gymnasium policy on ``sim.gym``'s envs."""

from __future__ import annotations

import numpy as np
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra

from .arenas import CONF_DIR
from .config import load
from .controllers import Tunable
from .errors import ConfigError
from .schemas import register


def controller_policy(name: str, env, *overrides: str, theta: np.ndarray | None = None):
    """Controller ``name`` of the ``controller`` group acting on ``env``'s observations (``sim.gym.LabPolicy``).

    Parameters
    ----------
    name : an option of conf/controller (``fusion_wdo``, ``dwa``, ``fwdo_paper``, ...)
    env : a KheperaNav-v0 env, single or vector (a controller that reads the map needs one arena)
    overrides : Hydra overrides of the controller (``controller.settings.k_rep=0.5``)
    theta : a tunable controller's parameters; default its preset, and for one tuned in a job
        (``params=tuned``) they must be given

    Raises
    ------
    ConfigError
        An unknown controller or bad override, one tuned in a job without ``theta``, or a map reader
        over several arenas.
    """
    from sim.gym import LabPolicy

    controller = _controller(name, overrides)
    if theta is None and isinstance(controller, Tunable):
        if controller.tuned or controller.params_from:
            raise ConfigError(f"controller {name!r} is tuned in a job: pass its parameters as theta")
        theta = controller.preset()
    base = getattr(env, "unwrapped", env)
    if controller.needs_map and len(base.arenas) > 1:
        raise ConfigError(f"controller {name!r} reads the map: give it an env of one arena")
    return LabPolicy(controller.policy(base.arenas[0], theta, base.dt_s), env)


def _controller(name: str, overrides):
    register()
    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3", job_name="gym"):
            cfg = compose("config", overrides=[f"controller={name}", *overrides])
    except Exception as error:  # noqa: BLE001 - Hydra's composition errors are of several kinds
        raise ConfigError(f"controller={name}: {str(error).splitlines()[0]}") from None
    finally:
        GlobalHydra.instance().clear()
    return load(cfg).controller
