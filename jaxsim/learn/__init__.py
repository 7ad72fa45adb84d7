"""Learning under the supervisor: potential-based shaping from the closed loop (:mod:`jaxsim.learn.shaping`) and
PPO over a categorical distribution masked by plant ∧ Ψ (:mod:`jaxsim.learn.masked`)."""
