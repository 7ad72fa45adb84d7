"""Multi-agent planar contact manipulation in Brax/MJX (the seed's §3 example) under a synthesized supervisor."""


def __getattr__(name: str):
    """``Env`` (:mod:`jaxsim.manipulation.brax_env`, the Brax-conventional environment) is imported on first use."""
    if name in ("Env", "event_map", "EventMap"):
        from jaxsim.manipulation import brax_env as _brax_env

        return getattr(_brax_env, name)
    raise AttributeError(f"module 'jaxsim.manipulation' has no attribute {name!r}")
