"""railwear: track layout optimisation for minimum wheel wear.

Layers (see docs/architecture.md): physics kernels (profiles, contact, track, vehicle, dynamics),
validated domain objects, and orchestration (simulation, study, CLI). SI units inside.

The entry points a Python user needs are here (imported on first use, so that ``import
railwear`` stays light)::

    import railwear
    s = railwear.Scenario(radius_m=375.0, superelevation_m=0.08, creep="polach")
    r = railwear.simulate(s)                 # SimulationResult: .summary(), .to_dataframe()
    c = railwear.steady_curving(s)           # the steady state on the ideal curve
    spec = railwear.load_study("examples/paper_375m.toml", quick=True)
    railwear.run_study(spec, "out/study")    # resumable; then:
    railwear.read_summary("out/study"), railwear.cases_dataframe("out/study")
    railwear.load_summary("out/study").optimum   # the same summary as a typed StudySummary
"""

from importlib import import_module
from importlib.metadata import PackageNotFoundError, version
from typing import Any

try:
    __version__ = version("railwear")
except PackageNotFoundError:  # running from a source tree without installation
    __version__ = "0.0.0+unknown"

from railwear.errors import InputError, SolverError  # noqa: E402

#: public name -> module that defines it
_LAZY = {
    "Scenario": "railwear.scenario",
    "simulate": "railwear.dynamics.simulate",
    "SimulationResult": "railwear.dynamics.simulate",
    "steady_curving": "railwear.dynamics.curving",
    "CurvingResult": "railwear.dynamics.curving",
    "load_study": "railwear.study.studyfile",
    "run_study": "railwear.study.pipeline",
    "read_summary": "railwear.study.pipeline",
    "load_summary": "railwear.study.pipeline",
    "StudySummary": "railwear.study.records",
    "case_table": "railwear.study.results",
    "cases_dataframe": "railwear.study.results",
}

__all__ = ["InputError", "SolverError", "__version__", *_LAZY]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'railwear' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
