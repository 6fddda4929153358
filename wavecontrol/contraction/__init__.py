"""Contraction: rates of subsystems (`rates`), the paper's coupling-metric
and tau-form conditions (`conditions`), and the paper's theorems as checked
certificates (`certify`).  The private modules hold what these share: the
argument checks and formatting (`_checks`), the wrapped dynamics and their
Jacobian (`_dynamics`), and the parsing of the points to evaluate at
(`_points`)."""

from .rates import ContractionResult, contraction_rate
from .conditions import (CouplingMetricResult, TauConditionResult,
                         coupling_metric_condition, pd_coupling_gain,
                         tau_form_condition)
from .certify import Certificate, Condition, DiffusionPair, certify

__all__ = [
    "ContractionResult", "CouplingMetricResult", "TauConditionResult",
    "contraction_rate", "coupling_metric_condition", "pd_coupling_gain",
    "tau_form_condition",
    "Certificate", "Condition", "DiffusionPair", "certify",
]
