"""The FANUC inverse analysis through Pinocchio and the Robotics Toolbox, for the benchmark.

Both are built from kinacc's own linkage model (each pair's constant transforms and its z-axis
motion), so the three tools solve the same arm; each runs the job one sample at a time, as
their users do: Newton IK from the previous solution, then ``q̇ = J⁻¹ [v_p ; ω]`` and
``q̈ = J⁻¹ ([a_p ; α] − J̇ q̇)`` with the end-effector origin's velocity and acceleration.
Optional: install with ``pip install '.[bench]'``.
"""

from __future__ import annotations

import numpy as np

#: Newton stop on |pose error| (rad, and mm / length scale), as kinacc's Tolerances.position.
TOL = 1e-12


def point_targets(prescribed):
    """End-effector origin velocity/acceleration and angular ones from kinacc's (ω ; v_O)."""
    T = prescribed.pose
    p = T[:, :3, 3]
    w, v_O = prescribed.V[:, :3], prescribed.V[:, 3:6]
    alpha = prescribed.A[:, :3]
    a_O = prescribed.A[:, 3:6] + np.cross(w, v_O)
    v_p = v_O + np.cross(w, p)
    a_p = a_O + np.cross(alpha, p) + np.cross(w, np.cross(w, p))
    return T, v_p, w, a_p, alpha


def pinocchio_model(linkage):
    import pinocchio as pin

    model = pin.Model()
    parent = 0
    placement = np.eye(4)
    for pair in linkage.pairs:
        placement = placement @ pair.before
        joint = pin.JointModelRZ() if pair.kind == "R" else pin.JointModelPZ()
        parent = model.addJoint(parent, joint, pin.SE3(placement[:3, :3].copy(),
                                                       placement[:3, 3].copy()), pair.name)
        placement = pair.after.copy()
    placement = placement @ linkage.tool
    frame = model.addFrame(pin.Frame("end_effector", parent, 0,
                                     pin.SE3(placement[:3, :3].copy(), placement[:3, 3].copy()),
                                     pin.FrameType.OP_FRAME))
    return model, frame


def pinocchio_ik(model, data, frame, T, q, scale):
    """Newton IK with Pinocchio from ``q`` to the pose ``T`` (4, 4): ``q ← q + J⁻¹ log6``
    (local frame) until the error is below :data:`TOL`."""
    import pinocchio as pin

    target = pin.SE3(T[:3, :3].copy(), T[:3, 3].copy())
    local = pin.ReferenceFrame.LOCAL
    for _ in range(30):
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacement(model, data, frame)
        error = pin.log6(data.oMf[frame].actInv(target)).vector
        if np.linalg.norm(error[3:]) + np.linalg.norm(error[:3]) / scale < TOL:
            break
        q = q + np.linalg.solve(pin.computeFrameJacobian(model, data, q, frame, local), error)
    return q


def run_pinocchio(linkage, prescribed, q_start):
    """Per-sample IK + velocity + acceleration with Pinocchio; returns q, q̇, q̈ (N, 6)."""
    import pinocchio as pin

    model, frame = pinocchio_model(linkage)
    data = model.createData()
    T, v_p, w, a_p, alpha = point_targets(prescribed)
    world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    zero = np.zeros(model.nv)
    N = T.shape[0]
    Q, QD, QDD = (np.empty((N, model.nq)) for _ in range(3))
    q = np.array(q_start, dtype=float)
    scale = linkage.length_scale
    for k in range(N):
        q = pinocchio_ik(model, data, frame, T[k], q, scale)
        J = pin.computeFrameJacobian(model, data, q, frame, world)
        qd = np.linalg.solve(J, np.concatenate([v_p[k], w[k]]))
        pin.forwardKinematics(model, data, q, qd, zero)
        drift = pin.getFrameClassicalAcceleration(model, data, frame, world).vector
        qdd = np.linalg.solve(J, np.concatenate([a_p[k], alpha[k]]) - drift)
        Q[k], QD[k], QDD[k] = q, qd, qdd
    return Q, QD, QDD


def rtb_ets(linkage):
    import spatialmath as sm
    from roboticstoolbox import ET, ETS

    ets = ETS()
    placement = np.eye(4)
    for pair in linkage.pairs:
        placement = placement @ pair.before
        ets = ets * ET.SE3(sm.SE3(placement, check=False)) * (ET.Rz() if pair.kind == "R" else ET.tz())
        placement = pair.after.copy()
    return ets * ET.SE3(sm.SE3(placement @ linkage.tool, check=False))


def run_rtb(linkage, prescribed, q_start):
    """Per-sample IK + velocity + acceleration with the Robotics Toolbox's compiled ETS
    (fkine, jacob0, hessian0); returns q, q̇, q̈ (N, 6)."""
    ets = rtb_ets(linkage)
    T, v_p, w, a_p, alpha = point_targets(prescribed)
    N = T.shape[0]
    Q, QD, QDD = (np.empty((N, len(linkage.pairs))) for _ in range(3))
    q = np.array(q_start, dtype=float)
    scale = linkage.length_scale
    for k in range(N):
        for _ in range(30):
            Tq = ets.fkine(q).A
            e_p = T[k, :3, 3] - Tq[:3, 3]
            Re = T[k, :3, :3] @ Tq[:3, :3].T
            e_w = 0.5 * np.array([Re[2, 1] - Re[1, 2], Re[0, 2] - Re[2, 0], Re[1, 0] - Re[0, 1]])
            if np.linalg.norm(e_w) + np.linalg.norm(e_p) / scale < TOL:
                break
            q = q + np.linalg.solve(ets.jacob0(q), np.concatenate([e_p, e_w]))
        J = ets.jacob0(q)
        qd = np.linalg.solve(J, np.concatenate([v_p[k], w[k]]))
        J_dot = np.tensordot(ets.hessian0(q), qd, (0, 0))
        qdd = np.linalg.solve(J, np.concatenate([a_p[k], alpha[k]]) - J_dot @ qd)
        Q[k], QD[k], QDD[k] = q, qd, qdd
    return Q, QD, QDD


def _secant(Q, k, q_start):
    """Predictor for sample k: the previous solution advanced by the last step (``2 q_{k−1} −
    q_{k−2}``), the start for k = 0 — what a user's trajectory loop does without rates."""
    if k == 0:
        return np.array(q_start, dtype=float)
    if k == 1:
        return Q[0].copy()
    return 2 * Q[k - 1] - Q[k - 2]


def _batched_rates(J, v_p, w, drift_of):
    """``q̇ = J⁻¹ [v_p ; ω]`` for all samples in one stacked solve, then the drifts (per sample,
    they need q̇) and ``q̈ = J⁻¹ ([a_p ; α] − drift)`` likewise."""
    QD = np.linalg.solve(J, np.concatenate([v_p, w], axis=1)[..., None])[..., 0]
    return QD, drift_of(QD)


def run_pinocchio_batched(linkage, prescribed, q_start):
    """Pinocchio with a predictor and batched rates: Newton IK per sample from the secant
    predictor, the Jacobians kept, then ``q̇`` and ``q̈`` by stacked solves (the drift
    ``J̇ q̇`` per sample from ``forwardKinematics(q, q̇, 0)``); returns q, q̇, q̈ (N, 6)."""
    import pinocchio as pin

    model, frame = pinocchio_model(linkage)
    data = model.createData()
    T, v_p, w, a_p, alpha = point_targets(prescribed)
    world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    zero = np.zeros(model.nv)
    N = T.shape[0]
    Q = np.empty((N, model.nq))
    J = np.empty((N, 6, model.nv))
    scale = linkage.length_scale
    for k in range(N):
        Q[k] = q = pinocchio_ik(model, data, frame, T[k], _secant(Q, k, q_start), scale)
        J[k] = pin.computeFrameJacobian(model, data, q, frame, world)

    def drifts(QD):
        out = np.empty((N, 6))
        for k in range(N):
            pin.forwardKinematics(model, data, Q[k], QD[k], zero)
            out[k] = pin.getFrameClassicalAcceleration(model, data, frame, world).vector
        return out

    QD, drift = _batched_rates(J, v_p, w, drifts)
    QDD = np.linalg.solve(J, (np.concatenate([a_p, alpha], axis=1) - drift)[..., None])[..., 0]
    return Q, QD, QDD


def run_rtb_batched(linkage, prescribed, q_start):
    """The Robotics Toolbox with a predictor and batched rates: its compiled Newton–Raphson IK
    (``ETS.ik_NR``) per sample from the secant predictor, ``jacob0`` and ``hessian0`` per
    sample, then ``q̇`` and ``q̈`` by stacked solves; returns q, q̇, q̈ (N, 6)."""
    ets = rtb_ets(linkage)
    T, v_p, w, a_p, alpha = point_targets(prescribed)
    N = T.shape[0]
    n = len(linkage.pairs)
    Q = np.empty((N, n))
    J = np.empty((N, 6, n))
    H = np.empty((N, n, 6, n))
    for k in range(N):
        solution = ets.ik_NR(T[k], q0=_secant(Q, k, q_start), ilimit=30, slimit=1, tol=TOL**2,
                             joint_limits=False)
        Q[k] = solution[0]
        J[k] = ets.jacob0(Q[k])
        H[k] = ets.hessian0(Q[k])

    def drifts(QD):     # J̇ q̇ = (Σ_i H_i q̇_i) q̇
        return np.einsum("nijk,ni,nk->nj", H, QD, QD)

    QD, drift = _batched_rates(J, v_p, w, drifts)
    QDD = np.linalg.solve(J, (np.concatenate([a_p, alpha], axis=1) - drift)[..., None])[..., 0]
    return Q, QD, QDD
