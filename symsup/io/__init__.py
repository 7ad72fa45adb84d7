"""Readers and writers: libFAUDES .gen, Graphviz DOT."""
