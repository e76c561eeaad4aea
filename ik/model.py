"""Pinocchio models of machine URDFs: loading with readable errors, the TCP frame, limits, and the one
vectorised forward kinematics (poses, Jacobians, tool motion) of a URDF frame."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ik.errors import MachineError


def machine_model(spec):
    """The URDF of a machine file: (pinocchio model with the 'tcp' frame, tcp frame id,
    FrameKinematics of the tool_frame, the URDF's joint limits by name).

    A ``[spindle]`` joint of the URDF is locked out of the model (pinocchio's
    buildReducedModel: its link rides on its parent as a rigid body), so that the model's
    joints are the machine's axes; :func:`spindle_properties` gives its inertia and torque."""
    model = load_urdf(spec.urdf)
    if spec.snap_urdf_angles:
        snap_right_angles(model, spec.snap_urdf_angles)
    if spec.locked_joints:
        model = lock_joints(model, spec.locked_joints, spec.file)
    model = without_spindle(model, spec)
    urdf_joints = urdf_joint_limits(model)
    names = [str(j["name"]) for j in spec.joints]
    if names != list(urdf_joints):
        raise MachineError(f"[[joint]] tables must name the URDF's moving joints in its order "
                                      f"{list(urdf_joints)}, got {names}", file=spec.file)
    tcp_id = add_tcp_frame(model, spec.file, spec.tool_frame, spec.flange_T_tool)
    frame = FrameKinematics(model, frame_id(model, spec.tool_frame), np.arange(model.nq))
    return model, tcp_id, frame, urdf_joints


#: The most joints (and links) a machine may have: a URDF beyond it is refused before pinocchio
#: builds it (1000 joints took 24 GB inside the load).  Real machines have 3-9 axes.
MAX_JOINTS = 64
#: The largest URDF file read (bytes): a machine's URDF without meshes is a few tens of kB.
MAX_URDF_BYTES = 16 * 2 ** 20


def count_urdf_joints(path: Path) -> tuple[int, int]:
    """(moving joints, links) of a URDF, counted by a streaming XML parse, without building it."""
    moving, links, _ = scan_urdf(path)
    return moving, links


def scan_urdf(path: Path) -> tuple[int, int, list[str]]:
    """(moving joints, links, names of the continuous joints) of a URDF, by a streaming XML parse.

    Only the robot's own <joint> elements count: a <transmission> names its joint without a type."""
    import xml.etree.ElementTree as ET

    moving = links = 0
    continuous = []
    try:
        for _, el in ET.iterparse(str(path), events=("end",)):
            tag = el.tag.rsplit("}", 1)[-1]
            if tag == "joint" and el.get("type") not in (None, "fixed"):
                moving += 1
                if el.get("type") == "continuous":
                    continuous.append(str(el.get("name")))
            elif tag == "link":
                links += 1
            if tag in ("joint", "link"):
                el.clear()
    except ET.ParseError as e:
        raise MachineError(f"not a URDF (XML error: {e})", file=path) from None
    return moving, links, continuous


def without_spindle(model, spec):
    """``model`` with the spindle joint of ``spec`` locked at 0 (unchanged without one)."""
    import pinocchio as pin

    sp = getattr(spec, "spindle", None)
    if sp is None:
        return model
    if not model.existJointName(sp.name):
        if np.isfinite(sp.inertia):
            return model                # the spindle's inertia is given in the [spindle] table
        names = [str(n) for n in model.names[1:]]
        raise MachineError(f"[spindle] joint {sp.name!r} is not a joint of {Path(spec.urdf).name} "
                                      f"(its joints: {', '.join(names)}); name it, or give [spindle] inertia",
                           file=spec.file)
    jid = model.getJointId(sp.name)
    return pin.buildReducedModel(model, [jid], np.zeros(model.nq))


def spindle_properties(spec) -> tuple[float, float]:
    """(inertia about its axis in kg·m², URDF effort in N·m) of the spindle joint of ``spec``'s
    URDF: the inertia of the joint's subtree about the joint axis (nan, nan without one)."""
    import pinocchio as pin

    sp = getattr(spec, "spindle", None)
    if sp is None or spec.urdf is None:
        return float("nan"), float("nan")
    model = load_urdf(spec.urdf)
    if not model.existJointName(sp.name):
        return float("nan"), float("nan")
    jid = model.getJointId(sp.name)
    j = model.joints[jid]
    if j.nq != 1 or j.nv != 1:
        raise MachineError(f"[spindle] joint {sp.name!r} must be a revolute joint", file=spec.file)
    data = model.createData()
    q = np.zeros(model.nq)
    # the spindle's own inertia: the joint-space mass matrix entry at rest, (spindle column)
    M = pin.crba(model, data, q)
    effort = float(model.effortLimit[j.idx_v]) or float("nan")
    return float(M[j.idx_v, j.idx_v]), effort


def load_urdf(path: Path):
    """pinocchio.Model of a URDF file (fixed base); MachineError when pinocchio refuses it or
    when it is larger than any machine (MAX_JOINTS, MAX_URDF_BYTES).

    A continuous joint (URDF type "continuous": a revolute joint without position limits) is
    built as pinocchio's revolute joint of the same axis (JointModelRX/RY/RZ, RevoluteUnaligned)
    with position limits -inf and +inf.  pinocchio's own reading of it (JointModelRUBX/RUBY/RUBZ,
    RevoluteUnboundedUnaligned) holds (cos θ, sin θ), nq 2 and nv 1, which loses whole turns and
    would make every caller (FK, Jacobians, RNEA, ABA, integration, the servo plants) convert.
    The joint transform Rot(axis, θ) and the motion subspace are the same for both, so poses,
    Jacobians and dynamics at θ equal the unbounded joint's at (cos θ, sin θ) (tests/ik check it
    against pinocchio's reading): every machine joint keeps one coordinate, and a continuous
    joint is a revolute joint whose position limits are infinite (:func:`continuous_joints`).
    """
    import pinocchio as pin

    size = Path(path).stat().st_size
    if size > MAX_URDF_BYTES:
        raise MachineError(f"the URDF is {size / 2 ** 20:.0f} MiB, more than the {MAX_URDF_BYTES // 2 ** 20} MiB "
                           f"a machine's URDF needs", file=path)
    moving, links, continuous = scan_urdf(path)
    if moving > MAX_JOINTS or links > 4 * MAX_JOINTS:
        raise MachineError(f"the URDF has {moving} moving joints and {links} links; a machine may have at most "
                           f"{MAX_JOINTS} joints ({4 * MAX_JOINTS} links)", file=path)
    try:
        if not continuous:
            return pin.buildModelFromUrdf(str(path))
        model = pin.buildModelFromXML(_continuous_as_revolute(path))
    except (RuntimeError, ValueError) as e:
        raise MachineError(f"pinocchio cannot read this URDF: {str(e).strip().splitlines()[0]}", file=path) from None
    lo, hi = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    for name in filter(model.existJointName, continuous):
        iq = model.joints[model.getJointId(name)].idx_q
        lo[iq], hi[iq] = -np.inf, np.inf
    model.lowerPositionLimit, model.upperPositionLimit = lo, hi
    return model


def _continuous_as_revolute(path: Path) -> str:
    """The URDF text with each continuous joint typed "revolute" (position limits set afterwards;
    its effort and velocity limits kept, zero where it gives none, as URDF's default)."""
    import xml.etree.ElementTree as ET

    root = ET.parse(str(path)).getroot()
    for joint in root.findall("joint"):
        if joint.get("type") == "continuous":
            joint.set("type", "revolute")
            limit = joint.find("limit")
            if limit is None:
                limit = ET.SubElement(joint, "limit", effort="0", velocity="0")
            limit.set("lower", "-1")
            limit.set("upper", "1")
    return ET.tostring(root, encoding="unicode")


def continuous_joints(model) -> np.ndarray:
    """(n,) bool per moving joint in model order: revolute without position limits (a URDF's
    continuous joint, see :func:`load_urdf`)."""
    out = []
    for jid in range(1, model.njoints):
        j = model.joints[jid]
        iq = j.idx_q
        out.append(j.shortname().startswith("JointModelR") and not np.isfinite(model.lowerPositionLimit[iq])
                   and not np.isfinite(model.upperPositionLimit[iq]))
    return np.array(out, dtype=bool)


def snap_right_angles(model, tol: float) -> None:
    """Make the model's joint and frame rotations exact where they are right angles up to rounding:
    entries within ``tol`` of 0 or ±1 are set to it and the matrix is made orthonormal again (its
    polar factor U Vᵀ).  A URDF exported with rpy = "1.5708 …" leaves axes meant to be perpendicular
    3.7 µrad apart; on a 5-DoF arm that tilts the wrist's roll axis out of the plane of its pitch
    joints, and no configuration then points the tool exactly down."""
    import pinocchio as pin

    def snapped(M):
        R = np.array(M.rotation)
        for v in (0.0, 1.0, -1.0):
            R[np.abs(R - v) < tol] = v
        U, _, Vt = np.linalg.svd(R)
        return pin.SE3(U @ Vt, np.array(M.translation))

    for i in range(1, model.njoints):
        model.jointPlacements[i] = snapped(model.jointPlacements[i])
    for k in range(len(model.frames)):
        f = model.frames[k]
        f.placement = snapped(f.placement)
        model.frames[k] = f


def frame_id(model, name: str) -> int:
    """The id of frame ``name``; where a URDF names a joint and a link alike (or a locked joint
    left a fixed frame of its name), the link's body frame."""
    import pinocchio as pin

    try:
        return model.getFrameId(name)
    except ValueError:  # several frames match: pinocchio asks for the type
        return model.getFrameId(name, pin.FrameType.BODY)


def lock_joints(model, locked: dict, file):
    """The model with the ``locked`` joints (name -> value) held still: pinocchio's buildReducedModel
    (the locked joints' bodies become fixed parts of their parents)."""
    import pinocchio as pin

    unknown = [n for n in locked if not model.existJointName(n)]
    if unknown:
        raise MachineError(f"locked_joints {unknown} are not joints of the URDF", file=file)
    q = pin.neutral(model)
    for name, value in locked.items():
        j = model.joints[model.getJointId(name)]
        if j.nq != 1:
            raise MachineError(f"locked joint {name} has {j.nq} coordinates; only 1-DoF joints can be locked",
                               file=file)
        q[j.idx_q] = value
    return pin.buildReducedModel(model, [model.getJointId(n) for n in locked], q)


def add_tcp_frame(model, file, tool_frame: str, flange_T_tool: np.ndarray) -> int:
    """Add the tool centre point as frame 'tcp' on ``tool_frame``; return its id."""
    import pinocchio as pin

    if not model.existFrame(tool_frame):
        names = [f.name for f in model.frames]
        raise MachineError(f"tool_frame {tool_frame!r} is not a frame of the URDF (frames: {', '.join(names)})",
                           file=file)
    parent = model.frames[frame_id(model, tool_frame)]
    placement = parent.placement * pin.SE3(flange_T_tool[:3, :3].copy(), flange_T_tool[:3, 3].copy())
    frame = pin.Frame("tcp", parent.parentJoint, frame_id(model, tool_frame), placement, pin.FrameType.OP_FRAME)
    return model.addFrame(frame)


def urdf_joint_limits(model) -> dict:
    """name -> dict(position, velocity, torque) of each 1-DoF joint, in model order."""
    out = {}
    for jid in range(1, model.njoints):
        j = model.joints[jid]
        if j.nq != 1 or j.nv != 1:
            raise MachineError(f"joint {model.names[jid]} has {j.nq} coordinates; only 1-DoF joints are supported",
                               file=model.name)
        iq, iv = j.idx_q, j.idx_v
        out[model.names[jid]] = dict(
            position=(float(model.lowerPositionLimit[iq]), float(model.upperPositionLimit[iq])),
            velocity=float(model.velocityLimit[iv]) or None,
            torque=float(model.effortLimit[iv]) or None,
        )
    return out


class FrameKinematics:
    """Forward kinematics of one frame of a pinocchio model, vectorised over poses.

    The chain from the root to the frame is read once (pinocchio's conventions: joint
    placement times joint motion, 1-DoF revolute and prismatic joints only); then every
    step is a numpy operation on all poses at once.  ``fk`` and ``jacobian`` walk it from
    the root (Craig §3.6, §5.7: a revolute column is w × (p - o_i), w; a prismatic one
    w, 0); ``motion`` walks it from the frame back to the root with vectors only
    (Rodrigues turns, no 3 × 3 products per pose), which is what the path checks need at
    hundreds of thousands of samples.  ``order``: the model's coordinate of each machine
    joint; ``world``: a 4 × 4 transform from the model's world frame to the one results
    are wanted in.  ``model``, ``data`` and ``frame_id`` serve pinocchio's own per-pose
    algorithms (the numerical IK).
    """

    def __init__(self, model, frame_id: int, order: np.ndarray | None = None, world: np.ndarray | None = None):
        self.model, self.data, self.frame_id = model, model.createData(), frame_id
        self.order = np.arange(model.nq) if order is None else np.asarray(order)
        frame = model.frames[frame_id]
        self.nv = model.nv
        self.frame_R = np.array(frame.placement.rotation)
        self.frame_p = np.array(frame.placement.translation)[:, None]
        W = np.eye(4) if world is None else np.asarray(world, float)
        self.world_R, self.world_p = W[:3, :3], W[:3, 3:]
        self.chain = []  # (placement R, placement p, axis (3, 1), revolute, index in v), root to frame
        i = int(frame.parentJoint)
        while i > 0:
            j = model.joints[i]
            if j.nq != 1 or j.nv != 1:
                raise ValueError(f"joint {model.names[i]}: only 1-DoF joints are supported")
            jd = j.createData()
            j.calc(jd, np.zeros(1))
            S = np.array(jd.S).reshape(6)  # motion subspace: linear, angular
            revolute = bool(np.linalg.norm(S[3:]) > 0)
            if revolute and np.linalg.norm(S[:3]) > 1e-12:
                raise ValueError(f"joint {model.names[i]}: helical joints are not supported")
            M = model.jointPlacements[i]
            self.chain.insert(0, (np.array(M.rotation), np.array(M.translation)[:, None],
                                  (S[3:] if revolute else S[:3])[:, None], revolute, j.idx_v))
            i = int(model.parents[i])

    @classmethod
    def of_joints(cls, model, frame_id: int, joint_names: tuple[str, ...] = (), world=None) -> "FrameKinematics":
        """The frame's kinematics with the machine joints named ``joint_names`` (model order if unknown)."""
        names = tuple(joint_names)
        order = None
        if names and all(model.existJointName(n) for n in names):
            order = np.array([model.joints[model.getJointId(n)].idx_q for n in names])
        return cls(model, frame_id, order, world)

    def _model_rows(self, x: np.ndarray) -> np.ndarray:
        """(nv, k) model coordinates of machine joint values x (k, n), zero elsewhere."""
        out = np.zeros((self.nv, x.shape[0]))
        out[self.order] = np.asarray(x, float).T
        return out

    def fk(self, q: np.ndarray) -> np.ndarray:
        """(k, 4, 4) frame poses in the world frame for q (k, n)."""
        return self.fk_jacobian(q, jacobian=False)[0]

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """(k, 6, n) Jacobian at the frame origin, world axes, linear rows first."""
        return self.fk_jacobian(q)[1]

    def fk_jacobian(self, q: np.ndarray, jacobian: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
        """Poses and Jacobians in one walk from the root."""
        qm = self._model_rows(np.atleast_2d(q))
        k = qm.shape[1]
        R = np.broadcast_to(self.world_R, (k, 3, 3))
        p = np.broadcast_to(self.world_p[:, 0], (k, 3))
        origins, axes, kinds = [], [], []
        for R0, p0, axis, revolute, iv in self.chain:
            p = p + R @ p0[:, 0]
            R = R @ R0
            w = R @ axis[:, 0]  # the joint axis in the world frame (a joint turns about its own axis)
            if revolute:
                R = R @ _rotations(axis[:, 0], qm[iv])
            else:
                p = p + w * qm[iv][:, None]
            origins.append(p)
            axes.append(w)
            kinds.append((revolute, iv))
        T = np.zeros((k, 4, 4))
        T[:, :3, :3] = R @ self.frame_R
        T[:, :3, 3] = p + R @ self.frame_p[:, 0]
        T[:, 3, 3] = 1.0
        if not jacobian:
            return T, None
        J = np.zeros((k, 6, self.nv))
        tip = T[:, :3, 3]
        for o, w, (revolute, iv) in zip(origins, axes, kinds):
            if revolute:
                J[:, :3, iv] = np.cross(w, tip - o)
                J[:, 3:, iv] = w
            else:
                J[:, :3, iv] = w
        return T, J[:, :, self.order]

    def motion(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(k, 3) positions and (k, 3) linear velocities J_v(q) q̇ of the frame in the world frame."""
        pos, vel = np.empty((len(q), 3)), np.empty((len(q), 3))
        for s in range(0, len(q), CHUNK):
            p, v = self._motion(q[s:s + CHUNK], qd[s:s + CHUNK])
            pos[s:s + CHUNK], vel[s:s + CHUNK] = p.T, v.T
        return pos, vel

    def _motion(self, q, qd):
        """Tip position x and velocity u walked from the frame back to the root: with x, u in
        the frame of joint i, in its parent's frame they are x' = R0 Rj x + p0 and
        u' = R0 Rj (u + q̇ a × x) (revolute; Rj turns about a, so it commutes with a ×),
        x' = R0 (x + a q) + p0 and u' = R0 (u + a q̇) (prismatic).

        A joint about a coordinate axis ±e_j (every joint of most URDFs) is turned row by row in
        place (:func:`_turn_about_axis`): the same products and sums the general Rodrigues turn
        makes, without its terms that are zero; an identity placement rotation and zero
        placement offsets are skipped."""
        q, qd = self._model_rows(q), self._model_rows(qd)
        k = q.shape[1]
        x = np.repeat(self.frame_p, k, axis=1)
        u = np.zeros((3, k))
        x_, u_ = np.empty((3, k)), np.empty((3, k))  # the matmul targets, swapped with x, u
        tmp, tmp2 = np.empty(k), np.empty(k)
        for R0, p0, axis, revolute, iv in reversed(self.chain):
            a = axis[:, 0]
            j, sign = _unit_axis(a)
            if j < 0:  # a general axis: the Rodrigues turn of all three rows
                if revolute:
                    u = u + _cross(axis, x) * qd[iv]
                    c, s = np.cos(q[iv]), np.sin(q[iv])
                    x, u = _turn(a, c, s, x), _turn(a, c, s, u)
                else:
                    x = x + axis * q[iv]
                    u = u + axis * qd[iv]
            elif revolute:
                _turn_about_axis(j, sign, q[iv], qd[iv], x, u, tmp, tmp2)
            else:
                x[j] += q[iv] if sign > 0 else -q[iv]
                u[j] += qd[iv] if sign > 0 else -qd[iv]
            if not np.array_equal(R0, np.eye(3)):
                np.matmul(R0, x, out=x_)
                np.matmul(R0, u, out=u_)
                x, x_, u, u_ = x_, x, u_, u
            for i in np.flatnonzero(p0[:, 0]):
                x[i] += p0[i, 0]
        return self.world_R @ x + self.world_p, self.world_R @ u


#: Samples per vectorised pass (bounds the (3, k) temporaries).
CHUNK = 50_000


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b for (3, k) (or (3, 1)) component-major vectors."""
    return np.stack([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _turn(a: np.ndarray, c: np.ndarray, s: np.ndarray, x: np.ndarray) -> np.ndarray:
    """x (3, k) turned about the unit axis a (3,) by the angles with cosines c and sines s (k,)
    (Rodrigues: x c + (a × x) s + a (a·x)(1 - c))."""
    ax = a @ x
    return x * c + _cross(a[:, None], x) * s + a[:, None] * (ax * (1.0 - c))


def _unit_axis(a: np.ndarray) -> tuple[int, float]:
    """(j, sign) where a is exactly sign * e_j, else (-1, 0.0)."""
    nonzero = np.flatnonzero(a)
    if nonzero.size == 1 and abs(a[nonzero[0]]) == 1.0:
        return int(nonzero[0]), float(a[nonzero[0]])
    return -1, 0.0


def _turn_about_axis(j: int, sign: float, q: np.ndarray, qd: np.ndarray, x: np.ndarray, u: np.ndarray,
                     tmp: np.ndarray, tmp2: np.ndarray) -> None:
    """u += q̇ a × x, then x and u turned by q about a = sign * e_j, in place (rows (3, k); tmp,
    tmp2 (k,) scratch).  These are :func:`_cross` and :func:`_turn` with a's zero components
    dropped: with (j, j1, j2) cyclic, a × x has rows j1: -sign x_j2, j2: sign x_j1, j: 0, and
    a·x = sign x_j, so the turn is x_j1 c - sign x_j2 s, x_j2 c + sign x_j1 s, x_j c + x_j (1 - c);
    the products by ±1 and the sums with the zero terms are exact, so every row is the same
    number the general turn gives (up to the sign of a zero)."""
    j1, j2 = (j + 1) % 3, (j + 2) % 3
    np.multiply(x[j2], qd, out=tmp)
    np.multiply(x[j1], qd, out=tmp2)
    _cross_add(u, j1, j2, sign, tmp, tmp2)
    c, s = np.cos(q), np.sin(q)
    omc = 1.0 - c
    for v in (x, u):
        np.multiply(v[j2], s, out=tmp)
        np.multiply(v[j1], s, out=tmp2)
        v[j1] *= c
        v[j2] *= c
        _cross_add(v, j1, j2, sign, tmp, tmp2)
        np.multiply(v[j], omc, out=tmp)
        v[j] *= c
        v[j] += tmp


def _cross_add(v: np.ndarray, j1: int, j2: int, sign: float, a: np.ndarray, b: np.ndarray) -> None:
    """v[j1] -= sign·a and v[j2] += sign·b in place: the rows of (sign e_j) × w added, with
    w_j2 in ``a`` and w_j1 in ``b`` (subtracting instead of multiplying by -1: the same bits)."""
    if sign > 0:
        v[j1] -= a
        v[j2] += b
    else:
        v[j1] += a
        v[j2] -= b


def _rotations(a: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """(k, 3, 3) rotations about the unit axis a by each angle (Rodrigues' formula)."""
    K = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    c, s = np.cos(angle)[:, None, None], np.sin(angle)[:, None, None]
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)
