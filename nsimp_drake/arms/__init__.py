"""The arms: their model files, their dynamics (`ArmDynamics`, and `tree_table`, its
parameters for the compiled model), payloads, and the data that belongs to each arm
(limits come from the model file; default posture, link names, friction estimates and
tuned PID gains live in the arm's own module, e.g. `iiwa14`).

No code outside `arms/` names a link of a particular arm or one of its numbers.

May import: `nsimp_drake.validation`, `nsimp_drake.control` (the `ArmModel` interface and
`DynamicsTerms` it implements), pydrake's multibody modules.
"""
