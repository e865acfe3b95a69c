"""The rigid-body terms of the seed model, evaluated with a MultibodyPlant.

The seed writes `B(q) q̈ + C(q, q̇) q̇ + g(q) = τ − τ_ext`, Drake writes
`M v̇ + C(q, v) v = τ_g(q) + τ_app`. So `B = M`, `C q̇ = CalcBiasTerm` and
`g = −τ_g`. `ArmDynamics` implements `control.model_terms.ArmModel`.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame, JacobianWrtVariable

from nsimp_drake.arms.tree_table import tree_table
from nsimp_drake.control.model_terms import DynamicsTerms, linear_first


class ArmDynamics:
    """Evaluates `DynamicsTerms` of a fixed-base arm from a finalized MultibodyPlant.

    Works for any serial or branched arm whose every moving joint has one degree of
    freedom (revolute or prismatic) and whose base is welded to the world; then
    n = num_positions = num_velocities. The plant is not modified.
    """

    def __init__(self, plant: MultibodyPlant, frame_E: Frame):
        if not plant.is_finalized():
            raise ValueError("plant must be finalized")
        for index in plant.GetJointIndices():
            joint = plant.get_joint(index)
            if joint.num_velocities() > 1 or joint.num_positions() != joint.num_velocities():
                raise ValueError(
                    "ArmDynamics needs a fixed-base arm of one-degree-of-freedom joints; joint "
                    f"{joint.name()!r} ({joint.type_name()}) has {joint.num_positions()} positions "
                    f"and {joint.num_velocities()} velocities"
                )
        self.plant = plant
        self.frame_E = frame_E
        self.n = plant.num_velocities()
        self._context = plant.CreateDefaultContext()
        self._world = plant.world_frame()
        self._tree: np.ndarray | None | bool = False  # not built yet

    @property
    def tree(self) -> np.ndarray | None:
        """The plant's parameters as `control.rigid_body_kernel` evaluates them
        (`arms.tree_table`), or None for an arm with a moving joint that is not revolute.

        Built on first use and checked against the plant at a few states; raises
        RuntimeError where a term differs by more than 1e-9 relative (a bug, not an input).
        """
        if self._tree is False:
            table = tree_table(self.plant, self.frame_E, self._context)
            if table is not None:
                # Imported here: numba loads in a second, and only a compiled model needs it.
                from nsimp_drake.control import rigid_body_kernel
                self._compiled = rigid_body_kernel
                self._check_tree(table)
            self._tree = table
        return self._tree

    def compiled_terms(self, q: np.ndarray, v: np.ndarray) -> tuple:
        """(B, C q̇, g, J, J̇ q̇, X_WE as [R | p] (3, 4) [m]) at (q [rad], v [rad/s]), as in
        `terms` (linear first): from the compiled model (`tree`), the same numbers to
        rounding, in a few µs; from the plant for an arm without a table."""
        if self.tree is not None:
            return self._compiled.tree_terms(self._tree, q, v)
        terms = self.terms(q, v)
        return (terms.B, terms.Cv, terms.g, terms.J, terms.Jdot_v,
                terms.X_WE.GetAsMatrix34())

    def compiled_position(self, q: np.ndarray) -> np.ndarray:
        """p_WE(q) [m], as `pose(q).translation()`: from the compiled model where there is one."""
        if self.tree is not None:
            return self._compiled.tree_position_of_E(self._tree, q)
        return self.pose(q).translation()

    def compiled_mass_matrices_jacobians_and_poses(self, points: np.ndarray) -> tuple:
        """(B (k, n, n), J (k, 6, n) linear first, p_WE (k, 3) [m], R_WE (k, 3, 3)) at each row
        of `points` (k, n) [rad], as `mass_matrices_and_jacobians` and `poses_in_world`
        give them: from the compiled model where there is one."""
        if self.tree is None:
            return *self.mass_matrices_and_jacobians(points), *self.poses_in_world(points)
        B, J, X_WE = self._compiled.tree_mass_matrices_jacobians_and_poses(
            self._tree, np.ascontiguousarray(points, float))
        return B, J, X_WE[:, :, 3], X_WE[:, :, :3]

    def _check_tree(self, table: np.ndarray) -> None:
        rng = np.random.default_rng(0)
        for _ in range(3):
            q, v = rng.uniform(-1.5, 1.5, self.n), rng.uniform(-1.5, 1.5, self.n)
            expected = self.terms(q, v)
            compiled = self._compiled.tree_terms(table, q, v)
            for name, value, reference in zip(
                    ("B", "Cv", "g", "J", "Jdot_v", "X_WE"), compiled,
                    (expected.B, expected.Cv, expected.g, expected.J, expected.Jdot_v,
                     expected.X_WE.GetAsMatrix34())):
                scale = max(np.abs(reference).max(), 1.0)
                if not np.abs(value - reference).max() <= 1e-9 * scale:
                    raise RuntimeError(
                        f"the compiled model's {name} differs from the plant's at q = {q}: "
                        f"{np.abs(value - reference).max():.3g} (a bug in arms.tree_table or "
                        "control.rigid_body_kernel)")

    def _set(self, q: np.ndarray, v: np.ndarray | None = None) -> None:
        self.plant.SetPositions(self._context, q)
        if v is not None:
            self.plant.SetVelocities(self._context, v)

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """B(q) [kg m²]."""
        self._set(q)
        return self.plant.CalcMassMatrix(self._context)

    def bias(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """C(q, v) v [N m]: Coriolis, centrifugal and gyroscopic torques."""
        self._set(q, v)
        return self.plant.CalcBiasTerm(self._context)

    def coriolis_times(self, q: np.ndarray, v: np.ndarray, w: np.ndarray) -> np.ndarray:
        """C(q, v) w [N m] for the Christoffel-form Coriolis matrix, w of shape (n,) or (n, k).

        Drake only gives c(q, v) = C(q, v) v, a quadratic form in v whose symmetric
        bilinear form is the Christoffel C; polarization recovers it:
        C(q, v) w = ¼ [c(q, v + w) − c(q, v − w)]. The positions are set once, then only
        the velocities change between the 2k bias terms (2k is the least this needs: c is
        quadratic in v, and c(q, v) alone does not give c(q, w)).
        """
        w = np.asarray(w, float)
        columns = w.reshape(self.n, -1)
        k = columns.shape[1]
        velocities = np.concatenate((v[:, None] + columns, v[:, None] - columns), axis=1).T
        self.plant.SetPositions(self._context, q)
        biases = np.empty((2 * k, self.n))
        for i, velocity in enumerate(velocities):
            self.plant.SetVelocities(self._context, velocity)
            biases[i] = self.plant.CalcBiasTerm(self._context)
        return (0.25 * (biases[:k] - biases[k:]).T).reshape(w.shape)

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """g(q) [N m], the seed's sign: g = −τ_g."""
        self._set(q)
        return -self.plant.CalcGravityGeneralizedForces(self._context)

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """J(q): geometric Jacobian of E's origin in W, linear rows first, (6, n)."""
        self._set(q)
        return self._jacobian()

    def _jacobian(self) -> np.ndarray:
        return linear_first(self._jacobian_angular_first())

    def _jacobian_angular_first(self) -> np.ndarray:
        return self.plant.CalcJacobianSpatialVelocity(
            self._context, JacobianWrtVariable.kV, self.frame_E, np.zeros(3), self._world,
            self._world)

    def point_jacobian(self, q: np.ndarray, frame: Frame, p_FoFq_F: np.ndarray) -> np.ndarray:
        """Translational Jacobian (3, n) of point Fq of `frame`, in W: a force f_W there does τ = Jᵀ f."""
        self._set(q)
        return self.plant.CalcJacobianTranslationalVelocity(
            self._context, JacobianWrtVariable.kV, frame, np.asarray(p_FoFq_F, float),
            self._world, self._world,
        )

    def pose(self, q: np.ndarray) -> RigidTransform:
        """X_WE(q)."""
        self._set(q)
        return self.frame_E.CalcPoseInWorld(self._context)

    def terms(self, q: np.ndarray, v: np.ndarray) -> DynamicsTerms:
        """All of `DynamicsTerms` at (q, v), sharing one context update."""
        context = self._context
        self.plant.SetPositionsAndVelocities(context, np.concatenate((q, v)))
        Jdot_v = self.plant.CalcBiasSpatialAcceleration(
            context, JacobianWrtVariable.kV, self.frame_E, np.zeros(3), self._world, self._world
        ).get_coeffs()
        return DynamicsTerms(
            B=self.plant.CalcMassMatrix(context),
            Cv=self.plant.CalcBiasTerm(context),
            g=-self.plant.CalcGravityGeneralizedForces(context),
            J=self._jacobian(),
            Jdot_v=linear_first(Jdot_v),
            X_WE=self.frame_E.CalcPoseInWorld(context),
        )

    def mass_matrices_and_jacobians(self, points) -> tuple[np.ndarray, np.ndarray]:
        """B [kg m²] (k, n, n) and J, linear rows first, (k, 6, n) at each row of `points`.

        `points` (k, n) [rad], or a sequence of k configurations; one context update per point.
        """
        B = np.empty((len(points), self.n, self.n))
        J_angular_first = np.empty((len(points), 6, self.n))
        for i, q in enumerate(points):
            self.plant.SetPositions(self._context, q)
            B[i] = self.plant.CalcMassMatrix(self._context)
            J_angular_first[i] = self._jacobian_angular_first()
        return B, linear_first(J_angular_first, axis=1)

    def poses_in_world(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """X_WE at each row of `points` (k, n) [rad]: p_WE (k, 3) [m] and R_WE (k, 3, 3)."""
        X = np.empty((len(points), 3, 4))
        for i, q in enumerate(points):
            self.plant.SetPositions(self._context, q)
            X[i] = self.frame_E.CalcPoseInWorld(self._context).GetAsMatrix34()
        return X[:, :, 3], X[:, :, :3]
