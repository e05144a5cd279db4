"""``python -m airspring.numerics.mechanics``: regenerate the compiled dispatcher ``_dispatch.py``."""

from . import DISPATCHER, generate_dispatcher

DISPATCHER.write_text(generate_dispatcher())
print(f"wrote {DISPATCHER}")
