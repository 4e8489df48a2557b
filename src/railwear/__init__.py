"""railwear: track layout optimisation for minimum wheel wear.

Layers (see docs/architecture.md): physics kernels (profiles, contact, track, vehicle, dynamics),
validated domain objects, and orchestration (simulation, study, CLI). SI units inside.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("railwear")
except PackageNotFoundError:  # running from a source tree without installation
    __version__ = "0.0.0+unknown"

from railwear.errors import InputError  # noqa: E402

__all__ = ["InputError", "__version__"]
