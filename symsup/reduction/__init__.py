"""Supervisor reduction: small supervisors with the same control action.

:func:`reduce` (Su & Wonham 2004, :mod:`symsup.reduction.supreduce`) turns a supervisor S into a reduced one R
with L(R) ∩ L(G) = L(S/G) and Lm(R) ∩ Lm(G) = Lm(S/G); :func:`control_equivalent` checks that by language
equality; :mod:`symsup.reduction.guards` is the symbolic route (guards simplified against a care set).
"""
from symsup.reduction.check import closed_loop, control_equivalent, distinguishing_string
from symsup.reduction.supreduce import ControlData, Reduced, control_data, reduce

__all__ = ["reduce", "Reduced", "ControlData", "control_data", "closed_loop", "control_equivalent",
           "distinguishing_string"]
