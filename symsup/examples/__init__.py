"""Bundled example models (textbook plants, the seed's four-agent manipulation example, scalable families)."""
