"""Interfaces to files: configurations with units (TOML), measured records (CSV)."""
from .config import ConfigError, build_model, fragment_to_toml, load_config, merge_fragment, model_to_toml
from .records import RecordError, read_displacement, read_dma, read_record

__all__ = ["ConfigError", "build_model", "fragment_to_toml", "load_config", "merge_fragment", "model_to_toml",
           "RecordError", "read_displacement", "read_dma", "read_record"]
