"""Build the cerebellum from the composed YAML (configs/controller/dm_cb.yaml), as the controller does."""

from __future__ import annotations

from typing import Any

import numpy as np
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from cerebellum_lab.apps.main import CONFIG_DIR  # registers the schemas
from cerebellum_lab.control.cb_controller import cb_coding
from cerebellum_lab.control.cerebellum import CerebellarForwardModel
from cerebellum_lab.network.compiler import compile_network
from cerebellum_lab.network.spec import network_spec_from_config

LOWER, UPPER = np.radians([-110.0, 60.0]), np.radians([-30.0, 150.0])
POSTURE = {"shoulder_pan_joint": 0.0, "wrist_1_joint": -np.pi / 2, "wrist_2_joint": 0.0, "wrist_3_joint": 0.0}


def dm_cb_config(*overrides: str) -> dict[str, Any]:
    """``controller=dm_cb`` composed with ``overrides`` (keys below ``controller.``), as a plain dict, its
    networks laid out for the UR3's 2 joints (``network.dimensions``), as the controller lays them out for it."""
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=["controller=dm_cb", *(f"controller.{o}" for o in overrides)])
    plain: dict[str, Any] = OmegaConf.to_container(cfg.controller, resolve=True)  # type: ignore[assignment]
    for network in (plain["cb"]["network"], plain["dm"]["network"]):
        if network["dimensions"]["joints"] is None:
            network["dimensions"]["joints"] = len(LOWER)
    return plain


def forward_model(*overrides: str, seed: int = 0) -> CerebellarForwardModel:
    """The controller's cerebellum (YAML network and coding) with ``overrides`` below ``controller.``."""
    cb = dm_cb_config(*overrides)["cb"]
    network = compile_network(network_spec_from_config(cb["network"], key="controller.cb.network"), seed)
    return CerebellarForwardModel(network, cb_coding(cb["coding"], LOWER, UPPER, 0.08), seed)
