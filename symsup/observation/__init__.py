"""Supervisory control under partial observation: Σo ⊆ Σ, the projection P: Σ* → Σo*, normality and (relative)
observability with counterexamples, and the supremal controllable normal / relatively observable supervisors."""
from symsup.observation.checks import (Lookalikes, is_normal, is_observable, normality_counterexample,
                                       observability_counterexample)
from symsup.observation.supervisor import ObservedSupervisor
from symsup.observation.synthesis import OBSERVATIONS, supervise

__all__ = ["OBSERVATIONS", "Lookalikes", "ObservedSupervisor", "is_normal", "is_observable",
           "normality_counterexample", "observability_counterexample", "supervise"]
