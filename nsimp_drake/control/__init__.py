"""The control law as plain math: null-space basis and inverses, orientation error, gains,
the null-space impedance law (its r = 1 step also compiled with numba, `law_kernel`, with
the model's terms from `rigid_body_kernel`), the Cartesian impedance baseline's law, and
the joint-space baselines' differential IK, compiled (`differential_ik_kernel`).

Everything here is a function or a plain class of numpy arrays, so tests drive it
directly on random states. The model of the arm comes in through the `ArmModel`
protocol (`model_terms`), implemented by `arms.ArmDynamics`.

May import: `nsimp_drake.validation`, numpy, numba (`law_kernel`, `rigid_body_kernel` and
`differential_ik_kernel` only), and pydrake's math and common modules.
Never Drake's systems framework (`pydrake.systems`), and nothing else of this package.
"""
