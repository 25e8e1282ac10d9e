"""Comparison baselines of design.md section 5: guaranteed, montecarlo, tabular.

Each implements :class:`Baseline` (``plan`` / ``check`` / ``observe``) and returns
:class:`BaselinePlan` with GRASPER's own six monitored operators, so the experiment
runner drives them like the knowledge base.  ``make_baseline(name, seed)`` builds one.
"""

from __future__ import annotations

from grasper.baselines.bounds import ErrorBound, error_bound, friction_angle_limit_deg
from grasper.baselines.guaranteed import GuaranteedBaseline
from grasper.baselines.montecarlo import MonteCarloBaseline
from grasper.baselines.plan import Baseline, BaselinePlan, BaselineVerdict, monitored_operators
from grasper.baselines.tabular import TabularBaseline

__all__ = [
    "BASELINE_NAMES",
    "Baseline",
    "BaselinePlan",
    "BaselineVerdict",
    "ErrorBound",
    "GuaranteedBaseline",
    "MonteCarloBaseline",
    "TabularBaseline",
    "error_bound",
    "friction_angle_limit_deg",
    "make_baseline",
    "monitored_operators",
]

BASELINE_NAMES = ("guaranteed", "montecarlo", "tabular")


def make_baseline(name: str, seed: int) -> Baseline:
    """The baseline called ``name`` (one of ``BASELINE_NAMES``), seeded with ``seed``.

    Raises:
        ValueError: ``name`` is not a baseline.
    """
    if name == "guaranteed":
        return GuaranteedBaseline()
    if name == "montecarlo":
        return MonteCarloBaseline(seed)
    if name == "tabular":
        return TabularBaseline(seed)
    raise ValueError(f"`name` must be one of {BASELINE_NAMES}, got {name!r}")
