"""psofnn: jitter-suppressed trajectory planning and tracking for medical manipulators."""
from ._core import __version__, MAX_DOF, Robot  # noqa: F401
from . import robots  # noqa: F401

__all__ = ["__version__", "MAX_DOF", "Robot", "robots"]
