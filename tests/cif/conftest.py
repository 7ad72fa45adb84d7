"""Make the CIF test helpers (``cif_oracles``) importable under ``--import-mode=importlib``."""
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).parent))
