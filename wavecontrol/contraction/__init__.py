"""Contraction: rates (`rates`), the coupling-metric and tau-form
conditions, and the paper's theorems as checked certificates
(`certify`)."""

from .rates import (ContractionResult, CouplingMetricResult,
                    TauConditionResult, contraction_rate,
                    coupling_metric_condition, pd_coupling_gain,
                    tau_form_condition)
from .certify import Certificate, Condition, DiffusionPair, certify

__all__ = [
    "ContractionResult", "CouplingMetricResult", "TauConditionResult",
    "contraction_rate", "coupling_metric_condition", "pd_coupling_gain",
    "tau_form_condition",
    "Certificate", "Condition", "DiffusionPair", "certify",
]
