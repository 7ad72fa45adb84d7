"""Supervisors compiled to lookup tables and a JAX discrete-event runtime.

:mod:`jaxsim.des.components` (the DES a model runs as, and its state map), :mod:`jaxsim.des.tables` (the
tables and their evaluation), :mod:`jaxsim.des.compile` (``compile_supervisor``), :mod:`jaxsim.des.runtime`.
"""
from jaxsim.des.compile import compile_supervisor
from jaxsim.des.components import Components, des_components
from jaxsim.des.runtime import (NO_EVENT, DESState, apply, enabled, init, is_marked, plant_enabled, psi,
                                sample_event, step, successors, violated)
from jaxsim.des.tables import (DENSE_MAX_BYTES, DenseTable, DESTables, NodeTable, dense_bytes, dense_from_nodes,
                               evaluate_nodes, node_table, pad_nodes, psi_dense, psi_nodes, read_sizes, table_bytes)

__all__ = ["NO_EVENT", "DESState", "apply", "enabled", "init", "is_marked", "plant_enabled", "psi", "sample_event",
           "step", "successors", "violated", "DENSE_MAX_BYTES", "Components", "DenseTable", "DESTables", "NodeTable",
           "compile_supervisor", "des_components", "dense_bytes", "dense_from_nodes", "evaluate_nodes", "node_table",
           "pad_nodes", "psi_dense", "psi_nodes", "read_sizes", "table_bytes"]


def __getattr__(name: str):
    """``Env`` and friends (:mod:`jaxsim.des.env`) are imported on first use: they need Brax."""
    if name in ("Env", "Clock", "Optimum", "event_reward", "optimal_return", "closed_loop_mdp"):
        from jaxsim.des import env as _env

        return getattr(_env, name)
    raise AttributeError(f"module 'jaxsim.des' has no attribute {name!r}")
