"""jaxsim: vectorised JAX simulation — DES runtime for compiled supervisors, contact manipulation, nonprehensile dynamics."""
