"""Configuration: schema, named cases, TOML loading and ``--set`` overrides."""

from .cases import CASES, DEFAULT_CASE
from .loader import case_config, config_hash, load_config, to_dict, to_toml, validate
from .schema import DEFAULT_ELASTIC_SLIP_MM, Config, mode_label

__all__ = [
    "CASES",
    "DEFAULT_CASE",
    "DEFAULT_ELASTIC_SLIP_MM",
    "Config",
    "case_config",
    "config_hash",
    "load_config",
    "mode_label",
    "to_dict",
    "to_toml",
    "validate",
]
