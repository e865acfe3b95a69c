"""The vectorized `collect_log` gives what the one-sample-at-a-time code it replaced gave.

`per_sample_log_terms` below is that code, kept as the reference: for each logged sample,
the desired pose from `trajectory.sample(t)`, the pose (and its quaternion), Jacobian and
mass matrix of the true plant at q, e_t, e_v and ν on the basis anchored at q0 (damped near
singularities, as the law's is).
"""

import numpy as np
import pytest

from nsimp_drake.control.model_terms import linear_first
from nsimp_drake.control.nullspace import NullSpaceBasis, nullspace_inverse
from nsimp_drake.control.orientation import orientation_error
from nsimp_drake.control.singularity import nullspace_basis_at
from nsimp_drake.experiments.diagram import make_diagram
from nsimp_drake.experiments.scenario import load_scenario, task_dimension
from nsimp_drake.experiments.simulation import collect_log, make_simulator


def per_sample_log_terms(scenario, handles, t, q, v):
    """(p_WE, p_WE_desired, quat_WE, e_t, e_v, ν) one sample at a time: the code collect_log
    replaced."""
    count, n = q.shape
    m = task_dimension(scenario.controller)
    trajectory = handles.trajectory_source.trajectory()
    dynamics = handles.plant_dynamics
    basis = NullSpaceBasis.anchored_at(dynamics.jacobian(handles.q0)[:m])
    damping = getattr(scenario.controller, "singularity", None)
    p_WE, p_WE_desired, quat_WE = np.empty((count, 3)), np.empty((count, 3)), np.empty((count, 4))
    e_t, e_v, nu = np.empty((count, m)), np.empty((count, m)), np.empty((count, n - m))
    for k in range(count):
        desired = trajectory.sample(t[k])
        X_WE = dynamics.pose(q[k])
        J = dynamics.jacobian(q[k])[:m]
        p_WE[k] = X_WE.translation()
        quat_WE[k] = X_WE.rotation().ToQuaternion().wxyz()
        p_WE_desired[k] = desired.p_WE
        error = desired.p_WE - p_WE[k]
        if m == 6:
            error = np.concatenate((error, orientation_error(desired.R_WE, X_WE.rotation())))
        e_t[k] = error
        e_v[k] = linear_first(desired.V_WE)[:m] - J @ v[k]
        B = dynamics.mass_matrix(q[k])
        nu[k] = nullspace_inverse(nullspace_basis_at(basis, J, B, damping), B) @ v[k]
    return p_WE, p_WE_desired, quat_WE, e_t, e_v, nu


@pytest.mark.parametrize("file, overrides", [
    # Through the start hold into the first move, the full pose (r = 1).
    ("seed_benchmark.yaml", "{duration_s: 1.5, metrics_start_s: 0.1, disturbances: []}"),
    # Position only: r = 4, the anchored basis.
    ("seed_benchmark.yaml", "{duration_s: 1.2, metrics_start_s: 0.1, disturbances: [], "
                            "controller: {task_dimension: 3}}"),
    # Into the elbow-straight reach limit: ν on the damped basis there.
    ("singular_path.yaml", "{duration_s: 3.6}"),
    # A held pose and a joint-space baseline, through the 150 N hit.
    ("collision.yaml", "{duration_s: 1.3, metrics_start_s: 0.1, controller: "
                       "!JointPidConfig {}, disturbances: [!ForcePulse {start_s: 1.0, "
                       "force_W: [0, 150, 0]}]}"),
])
def test_vectorized_log_equals_the_per_sample_code(diagrams_dir, file, overrides):
    scenario = load_scenario(diagrams_dir / file, overrides)
    diagram, handles = make_diagram(scenario)
    simulator = make_simulator(scenario, diagram, handles)
    simulator.Initialize()
    simulator.AdvanceTo(scenario.duration_s)
    log = collect_log(scenario, handles, diagram, simulator.get_context(), 1.0)
    assert np.abs(log.v).max() > 0.05  # the arm moved: ν and e_v are not trivially zero
    expected = per_sample_log_terms(scenario, handles, log.t, log.q, log.v)
    for name, got, want in zip(("p_WE", "p_WE_desired", "quat_WE", "e_t", "e_v", "nu"),
                               (log.p_WE, log.p_WE_desired, log.quat_WE, log.e_t, log.e_v, log.nu),
                               expected):
        assert got.shape == want.shape, name
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * max(1.0, np.abs(want).max()),
                                   err_msg=name)
