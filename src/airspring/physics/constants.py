"""Physical constants used across the package, SI."""

__all__ = ["STANDARD_GRAVITY"]

#: standard acceleration of gravity [m/s^2] (CGPM 1901; ISO 80000-3)
STANDARD_GRAVITY = 9.80665
