"""Interfaces to files: configurations with units (TOML), measured records (CSV).

The names are imported on first use (``airspring.io.errors`` and ``airspring.io.arguments`` load
without the model and its compiled code, so the command line starts fast).
"""

#: public name -> the module of this package that defines it (imported on first use)
_EXPORTS = {
    **{
        name: ".config"
        for name in ("ConfigError", "build_model", "fragment_to_toml", "load_config", "merge_fragment", "model_to_toml")
    },
    **{name: ".records" for name in ("RecordError", "read_displacement", "read_dma", "read_record")},
}

__all__ = list(_EXPORTS)

from .._exports import lazy_exports  # noqa: E402

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
