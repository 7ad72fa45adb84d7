"""Supervisors compiled to lookup tables (:mod:`jaxsim.des.tables`) and a JAX discrete-event runtime
(:mod:`jaxsim.des.runtime`)."""
from jaxsim.des.runtime import (NO_EVENT, DESState, apply, enabled, init, is_marked, plant_enabled, psi,
                                sample_event, step, successors)
from jaxsim.des.tables import (DENSE_MAX_BYTES, DenseTable, DESTables, NodeTable, compile_supervisor,
                               component_arrays, dense_bytes, dense_from_nodes, dense_from_states,
                               node_table_from_bdds, node_table_from_states, pad_nodes, psi_dense, psi_nodes,
                               read_sizes, state_sizes, table_bytes)

__all__ = ["NO_EVENT", "DESState", "apply", "enabled", "init", "is_marked", "plant_enabled", "psi",
           "sample_event", "step", "successors", "DENSE_MAX_BYTES", "DenseTable", "DESTables", "NodeTable",
           "compile_supervisor", "component_arrays", "dense_bytes", "dense_from_nodes", "dense_from_states",
           "node_table_from_bdds", "node_table_from_states", "pad_nodes", "psi_dense", "psi_nodes",
           "read_sizes", "state_sizes", "table_bytes"]
