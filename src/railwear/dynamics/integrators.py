"""Time integrators of the equations of motion, behind one seam (issue 19 item 1).

An integrator advances a :class:`~railwear.dynamics.model.Model`'s state over a span of steps
of a run and writes the recorded outputs; the simulation (``railwear.dynamics.simulate``)
calls it span by span to show progress and take interrupts, and knows no scheme. A second
scheme (an implicit-explicit one for the creep damping, docs/vehicle-track.md 4.4) is a new
class here and an entry of :data:`INTEGRATORS`; the right-hand side does not change.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from railwear.dynamics import model as m
from railwear.errors import InputError


@dataclass
class Run:
    """The progress of one integration: the state ``x`` (changed in place), the step size
    ``dt_s`` [s], the run's ``n_steps``, the recording interval ``rec_every`` (steps), the
    records ``recs`` and their ``times`` [s] up to row ``irec``, the next ``step`` and the
    right-hand side's scratch (it carries the quasi-static solves' warm starts from span to
    span, so that a run in spans gives the numbers of a run in one span)."""

    x: np.ndarray
    dt_s: float
    n_steps: int
    rec_every: int
    recs: np.ndarray = field(repr=False)
    times: np.ndarray = field(repr=False)
    work: np.ndarray = field(repr=False)
    cand: np.ndarray = field(repr=False)
    irec: int = 0
    step: int = 0
    stopped: bool = False

    @classmethod
    def start(cls, model: m.Model, x0: np.ndarray, dt_s: float, n_steps: int,
              rec_every: int) -> Run:
        """A run of ``n_steps`` from ``x0`` (copied), records every ``rec_every`` steps."""
        L = model.state_layout
        n_rec = n_steps // rec_every + 1
        _dxdt, _rec, work, cand = m.scratch(L)
        return cls(np.array(x0, dtype=float), float(dt_s), int(n_steps), int(rec_every),
                   np.zeros((n_rec, L.nrec)), np.zeros(n_rec), work, cand)

    @property
    def done(self) -> bool:
        return self.stopped or self.step >= self.n_steps


class Integrator(Protocol):
    """The seam: a named scheme that advances a run to a step."""

    name: str
    description: str

    def advance(self, model: m.Model, run: Run, step_to: int) -> None:
        """Advance ``run`` to step ``step_to`` (``run.stopped`` set if the run ended early: a
        NaN power record, the wheel off its contact table)."""
        ...


@dataclass(frozen=True)
class ExplicitRK4:
    """Classical fixed-step Runge-Kutta 4 (``model.rk4_advance``), the reference scheme: its
    step is held by the fastest mode of the model (docs/vehicle-track.md 4.4)."""

    name: str = "rk4"
    description: str = "classical explicit Runge-Kutta 4, fixed step"

    def advance(self, model: m.Model, run: Run, step_to: int) -> None:
        step_to = min(int(step_to), run.n_steps)
        irec, stopped = m.rk4_advance(run.x, run.step, step_to, run.n_steps, run.dt_s,
                                      run.rec_every, run.recs, run.times, run.irec, run.work,
                                      run.cand, *model.args)
        run.irec, run.step, run.stopped = int(irec), step_to, bool(stopped)


#: the integrators by name (one registry of the vocabulary)
INTEGRATORS: dict[str, Integrator] = {i.name: i for i in (ExplicitRK4(),)}


def integrator(name: str) -> Integrator:
    """The registered integrator ``name``."""
    try:
        return INTEGRATORS[name]
    except KeyError:
        raise InputError(f"integrator: {name!r} is not one of {', '.join(INTEGRATORS)}") from None
