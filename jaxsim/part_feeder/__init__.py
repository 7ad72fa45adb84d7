"""The part feeder scenario: a belt carries a planar part past N active fences that orient it by contact."""
