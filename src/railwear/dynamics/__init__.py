"""Vehicle-track dynamics: model assembly, compiled equations of motion, integration and
evaluation. ``railwear.dynamics.simulate(scenario)`` runs one scenario (the team contract);
the module of the same name is ``railwear.dynamics.simulate`` in ``sys.modules``."""

from railwear.dynamics.simulate import SimulationResult, simulate  # noqa: F401

__all__ = ["SimulationResult", "simulate"]
