"""The ``transport`` scenario: N robots dock on a box and push it to a goal (:mod:`jaxsim.transport.scenario`)."""
