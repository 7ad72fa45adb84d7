"""Multi-agent planar contact manipulation in Brax/MJX (the seed's §3 example) under a synthesized supervisor."""
