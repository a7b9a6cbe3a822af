"""The actuator, the target and the request: parameters, the SEA's physics (``plant``, the
only place it is written), weights, the desired-torque filter, motions, the specification
and the paper's numbers (``paper``, data only). Imports nothing above it."""
