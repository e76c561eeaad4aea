"""A Machine: one kinematics module with its work frame, TCP, limits and checks; solves via points."""
from __future__ import annotations

import importlib
import math
from dataclasses import replace

import numpy as np

from gcode.toolpath import ViaPoints
from ik.consistency import check_jumps, check_limits, may_jump
from ik.describe import machine_dict
from ik.errors import IKError, MachineError, PointError
from ik.inverse_jacobian import rates_and_steps
from ik.jointpath import JointLimits, JointPath
from ik.limits import joint_limits
from ik.machine_file import TOOL_ROTATIONS, MachineSpec, read_machine_file
from ik.registry import machine_path
from ik.reach import check_axis, check_pose, check_rotary_words
from ik.se3 import from_xyz_rpy, inverse, rot, transform
from ik.task import task_rows
from ik.tool_rotation import free_rotation

#: kinematics name in a machine file -> module in ik/kinematics
KINEMATICS = {
    "cartesian": "cartesian",
    "head-head-5axis": "head",
    "head-table-5axis": "head",
    "lathe": "lathe",
    "planar-2r": "planar2r",
    "scara": "scara",
    "table-table-5axis": "trunnion",
    "ur": "ur",
    "urdf": "urdf",
}
#: via points per block of a closed-form solve
BLOCK = 65536


def load_machine(name_or_path, *, work_origin=None, tool=None, config=None, tool_rotation=None) -> "Machine":
    """The built-in machine ``name`` or the machine file at a path.

    work_origin, tool: (x, y, z[, rx, ry, rz]) in m and rad (URDF roll-pitch-yaw), or a string
    "x,y,z[,rx,ry,rz]" in the same units: replace the file's work frame (G-code zero in the
    base frame) and TCP (in the tool_frame).  config: IK branch name.  tool_rotation: "fixed"/"free".
    """
    from ik.published import is_published, published_spec

    if is_published(name_or_path):  # a published model (example-robot-data): its generated machine file
        spec = published_spec(str(name_or_path))
        path = spec.file
    else:
        path = machine_path(name_or_path)
        spec = read_machine_file(path)
    changes = {}
    if work_origin is not None:
        changes["base_T_work"] = _placement(work_origin, "work origin", path)
    if tool is not None:
        changes["flange_T_tool"] = _placement(tool, "tool", path)
    if config is not None:
        changes["config"] = str(config)
    if tool_rotation is not None:
        if tool_rotation not in TOOL_ROTATIONS:
            raise MachineError(f"tool rotation {tool_rotation!r}; use one of {', '.join(TOOL_ROTATIONS)}", file=path)
        changes["tool_rotation"] = tool_rotation
    return Machine(replace(spec, **changes))


def _placement(value, what: str, path) -> np.ndarray:
    if isinstance(value, str):
        try:
            value = [float(x) for x in value.split(",")]
        except ValueError:
            raise MachineError(f"{what} {value!r} must be x,y,z[,rx,ry,rz] numbers", file=path) from None
    v = np.asarray(value, dtype=float).ravel()
    if v.size not in (3, 6) or not np.all(np.isfinite(v)):
        raise MachineError(f"{what} needs 3 or 6 finite numbers (x,y,z[,rx,ry,rz]), got {v.size}", file=path)
    return from_xyz_rpy(v[:3], v[3:] if v.size == 6 else np.zeros(3))


def _middle(position: np.ndarray) -> np.ndarray:
    """The middle of each joint's position range; 0 (or the nearest end) where it has no middle."""
    with np.errstate(invalid="ignore"):
        mid = position.mean(axis=1)
    return np.where(np.isfinite(mid), mid, np.clip(0.0, position[:, 0], position[:, 1]))


class Machine:
    """Kinematics + limits of one machine, in the G-code (work) frame; see TEAM.md's Machine API."""

    def __init__(self, spec: MachineSpec):
        if spec.kinematics not in KINEMATICS:
            raise MachineError(f"kinematics {spec.kinematics!r} is unknown; known: {', '.join(sorted(KINEMATICS))}",
                               file=spec.file)
        self.spec = spec
        self._model = self._tcp_id = frame = urdf_joints = None
        if spec.urdf is not None:
            from ik.model import machine_model

            self._model, self._tcp_id, frame, urdf_joints = machine_model(spec)
        self.limits: JointLimits = joint_limits(spec, urdf_joints)
        module = importlib.import_module(f"ik.kinematics.{KINEMATICS[spec.kinematics]}")
        self.kin = module.Kinematics(spec, self.limits, frame)
        n = self.kin.n
        self.home = spec.home if spec.home is not None else _middle(self.limits.position)
        if len(self.home) != n:
            raise MachineError(f"home has {len(self.home)} values for {n} joints", file=spec.file)
        lo, hi = self.limits.position.T
        if np.any((self.home < lo) | (self.home > hi)):
            j = int(np.argmax((self.home < lo) | (self.home > hi)))
            raise MachineError(f"home of joint {self.joint_names[j]} is {self.home[j]:g}, "
                                          f"outside its position limits [{lo[j]:g}, {hi[j]:g}]", file=spec.file)
        if self.kin.branch_names:
            self.kin.branch_index(self.home, spec.config)  # a named config must exist
        self.work_T_base = inverse(spec.base_T_work)
        if spec.config is not None and not self.kin.branch_names:
            raise MachineError(f"config {spec.config!r}: numerical IK has no named branches; "
                                          f"its configuration follows home = {list(self.home)}", file=spec.file)
        self._tool_T_flange = inverse(spec.flange_T_tool)
        self.wrapped_axes = ""  # rotary axes that take the shortest way (LinuxCNC's WRAPPED_ROTARY)
        if spec.kinematics_mode == "identity" or "identity" in spec.mcodes.values() or \
                any(j.get("wrapped") for j in spec.joints):
            from ik.identity import LETTERS, joint_axes

            axes = joint_axes(self)  # a machine file that switches to identity kinematics must say how
            self.wrapped_axes = "".join(LETTERS[a] for a, j in zip(axes, spec.joints) if j.get("wrapped"))
            if set(self.wrapped_axes) - set("ABC"):
                raise MachineError(f"wrapped = true on a linear axis ({self.wrapped_axes}): only rotary axes "
                                   "(A, B, C) wrap", file=spec.file)
        self.spindle = spec.spindle
        self.spindle_inertia = math.nan
        if self.spindle is not None:
            self._init_spindle()

    def _init_spindle(self) -> None:
        from ik.model import spindle_properties

        sp = self.spindle
        if sp.name in self.joint_names:
            raise MachineError(f"[spindle] joint {sp.name!r} is also a [[joint]]: the spindle "
                                               "is planned apart from the axes", file=self.spec.file)
        inertia, effort = spindle_properties(self.spec) if self.spec.urdf is not None else (math.nan, math.nan)
        self.spindle_inertia = inertia if math.isfinite(inertia) else sp.inertia
        if not math.isfinite(sp.torque) and math.isfinite(effort):
            self.spindle = replace(sp, torque=effort)

    # -- the Machine API -------------------------------------------------------------
    name = property(lambda self: self.spec.name)
    kinematics = property(lambda self: self.spec.kinematics)
    joint_names = property(lambda self: self.kin.joint_names)
    servo_rate = property(lambda self: self.spec.servo_rate)
    base_T_work = property(lambda self: self.spec.base_T_work.copy())
    tool_frame = property(lambda self: self.spec.tool_frame)
    urdf = property(lambda self: self.spec.urdf)
    default_tolerance = property(lambda self: self.spec.default_tolerance)

    def tool_pose(self, q) -> np.ndarray:
        """(k, 4, 4) TCP poses in the G-code frame."""
        return self.work_T_base @ self.kin.fk(np.atleast_2d(q)) @ self.spec.flange_T_tool

    def tool_position(self, q) -> np.ndarray:
        """(k, 3) TCP positions in the G-code frame."""
        if hasattr(self.kin, "tool_motion"):
            return self._to_work(self.kin.tool_motion(np.atleast_2d(q), None, self.spec.flange_T_tool[:3, 3]))
        return self.tool_pose(q)[:, :3, 3]

    def tool_motion(self, q, qd):
        """(k, 3) TCP positions and velocities J_v(q) q̇ in the G-code frame from the kinematics' own
        elementwise closed form (table-table mills: the TCP is fixed in the machine), else None."""
        if not hasattr(self.kin, "tool_motion"):
            return None
        p, v = self.kin.tool_motion(np.atleast_2d(q), np.atleast_2d(qd), self.spec.flange_T_tool[:3, 3])
        return self._to_work(p), self._to_work(v, False)

    def _to_work(self, p: np.ndarray, point: bool = True) -> np.ndarray:
        """Base-frame points (or, point False, vectors) (k, 3) in the G-code frame."""
        R, t = self.work_T_base[:3, :3], self.work_T_base[:3, 3]
        if not np.array_equal(R, np.eye(3)):
            p = np.ascontiguousarray(p) @ R.T
        return p + t if point and np.any(t != 0) else p

    def jacobian(self, q) -> np.ndarray:
        """(6, n) at the TCP for one q (n,), G-code frame axes, linear rows first."""
        return self._jacobians(np.atleast_2d(np.asarray(q, dtype=float)))[0]

    def jacobians(self, q: np.ndarray) -> np.ndarray:
        """(k, 6, n) at the TCP for joint positions q (k, n), G-code frame axes, linear rows first."""
        return self._at_tcp(*self.kin.fk_jacobian(np.atleast_2d(np.asarray(q, dtype=float))))

    _jacobians = jacobians

    def _at_tcp(self, T: np.ndarray, J: np.ndarray) -> np.ndarray:
        """Flange Jacobians J (base axes) at flange poses T moved to the TCP, G-code axes."""
        r = np.einsum("kij,j->ki", T[:, :3, :3], self.spec.flange_T_tool[:3, 3])  # flange -> TCP, base axes
        # Jv = J_v - r x J_w, the cross product written out row by row as np.cross computes it
        # (r_a w_b - r_b w_a), without its axis moves and broadcast copies
        w = J[:, 3:]
        Jv, c, tmp = np.empty((len(J), 3, J.shape[2])), np.empty((len(J), J.shape[2])), np.empty((len(J), J.shape[2]))
        for row, (a, b) in enumerate(((1, 2), (2, 0), (0, 1))):
            np.multiply(r[:, a, None], w[:, b], out=c)
            np.multiply(r[:, b, None], w[:, a], out=tmp)
            c -= tmp
            np.subtract(J[:, row], c, out=Jv[:, row])
        R = self.work_T_base[:3, :3]
        return np.concatenate([R @ Jv, R @ J[:, 3:]], axis=1)

    def solve(self, via: ViaPoints, seed: np.ndarray | None = None, *, rates: bool = True) -> JointPath:
        """Joint positions, directions dθ/ds and sigma_min at every via point (IKError with the line).

        Closed forms run in blocks of ``BLOCK`` via points (overlapping by one, each continuing
        from the last), which bounds the memory of long programs; numerical IK runs in one.
        Without ``rates`` the path's dq_ds and sigma_min are nan (for a caller that reads only q,
        the TOPP bound): the same q, refused at the same points with the same errors (where a
        joint step could be a jump, the full solve runs to check it), without the Jacobians.
        """
        if via.identity is not None and via.identity.any():  # rows in identity kinematics ([mcodes])
            from ik.identity import solve_mixed

            return solve_mixed(self, via)
        k, n = len(via), self.kin.n
        q = np.zeros((k, n))
        dq_ds, sigma = (np.zeros((k, n)), np.zeros(k)) if rates else (np.full((k, n), np.nan), np.full(k, np.nan))
        try:
            check_rotary_words(via.rotary, self.kin.rotary_words)
            R, omega = self._tool_motion(via, rates)
            block = BLOCK if self.kin.branch_names else max(k, 1)
            first = seed = self.home if seed is None else np.asarray(seed, float)
            for start in range(0, k, block):
                a, e = max(start - 1, 0), min(start + block, k)
                if rates:
                    q[a:e], dq_ds[a:e], sigma[a:e] = self._solve_rows(via, R, omega, a, e, seed)
                elif self._solve_positions(via, R, a, e, seed, q):
                    return self.solve(via, first)  # a step the jump check must look at
                seed = q[e - 1]
        except PointError as err:
            raise IKError(f"{self.name}: {err.message}", line=int(via.line[err.index])) from None
        if self.kin.never_singular and rates:
            sigma = np.full(k, np.inf)
        return JointPath(joint_names=self.joint_names, q=q, dq_ds=dq_ds, sigma_min=sigma, via=via)

    def _reached(self, via, R, a: int, e: int, seed, jacobian: bool):
        """IK of via points a..e-1 and the checks that it reached them: (q, flange poses and
        Jacobians (None without ``jacobian``), target TCP poses in the work frame)."""
        T_work = transform(R[a:e], via.position[a:e])
        T_flange = self.spec.base_T_work @ T_work @ self._tool_T_flange
        q = self.kin.solve(T_flange, seed, self.spec.config, via.rotary[a:e])
        T_f, J_f = self.kin.fk_jacobian(q) if jacobian else (self.kin.fk(q), None)
        T_reached = self.work_T_base @ T_f @ self.spec.flange_T_tool
        if self.follows_tool_axis_only:
            check_axis(T_reached, T_work, self.spec.max_tool_rotation_rate)
            T_work = T_reached  # the rotation about the axis is what the IK chose
        else:
            check_pose(T_reached, T_work, with_orientation=max(self.kin.task_rows) >= 3)
        check_limits(q, self.limits, self.joint_names, self.kin.revolute)
        return q, T_f, J_f, T_work

    def _solve_positions(self, via, R, a: int, e: int, seed, out: np.ndarray) -> bool:
        """q of via points a..e-1 into ``out`` with every check of :meth:`_solve_rows` but the
        jump check; True (and nothing written) where a joint step could be a jump."""
        try:
            q = self._reached(via, R, a, e, seed, jacobian=False)[0]
        except PointError as err:
            raise PointError(err.index + a, err.message) from None
        if not self.kin.never_singular and may_jump(q):
            return True
        out[a:e] = q
        return False

    def _solve_rows(self, via, R, omega, a: int, e: int, seed):
        """IK, checks and joint rates of via points a..e-1 (PointError indices are global)."""
        try:
            q, T_f, J_f, T_work = self._reached(via, R, a, e, seed, jacobian=True)
            # a unique, everywhere-regular IK cannot flip; elsewhere only a joint step beyond the
            # jump check's floor can be a flip, and only then are the predicted steps needed
            jumps = not self.kin.never_singular and may_jump(q)
            V = np.concatenate([via.tangent[a:e], omega[a:e]], axis=1)
            J, V, dx = task_rows(self._at_tcp(T_f, J_f), V, T_work, self.kin.task_rows, self.follows_tool_axis_only,
                                 jumps)
            held = getattr(self.kin, "held", None)  # joints the task leaves still (ik.kinematics.urdf)
            if held is not None and held.any():
                dq_ds = np.zeros((e - a, self.kin.n))
                dq_ds[:, ~held], sigma, part = rates_and_steps(J[:, :, ~held], V, dx, jumps)
                if jumps:
                    steps = np.zeros((max(e - a - 1, 0), self.kin.n))
                    steps[:, ~held] = part
            else:
                dq_ds, sigma, steps = rates_and_steps(J, V, dx, jumps)
            if jumps:
                check_jumps(q, steps, sigma, self.joint_names)
        except PointError as err:
            raise PointError(err.index + a, err.message) from None
        return q, dq_ds, sigma

    def targets(self, via: ViaPoints) -> np.ndarray:
        """(k, 4, 4) TCP poses in the G-code frame the via points ask for."""
        return transform(self._tool_motion(via)[0], via.position)

    @property
    def chooses_tool_rotation(self) -> bool:
        """The rotation about the tool axis is chosen along the path (tool_rotation = "free")."""
        return self.spec.tool_rotation == "free" and 5 in self.kin.task_rows and bool(self.kin.branch_names)

    def _tool_motion(self, via: ViaPoints, rates: bool = True):
        """Tool orientations (k, 3, 3) and their angular rates per metre of path (k, 3; None
        without ``rates``), work frame."""
        R = self.kin.orientation(via.rotary)
        omega = self.kin.angular_rate(via.rotary, via.rotary_rate) if rates else None
        if self.chooses_tool_rotation and len(via):  # turned about the tool axis by psi(s)
            psi, dpsi = free_rotation(self, via.position, R, self.spec.max_tool_rotation_rate)
            R = R @ rot(2, psi)
            if rates:
                omega = omega + R[:, :, 2] * dpsi[:, None]
        return R, omega

    @property
    def follows_tool_axis_only(self) -> bool:
        """tool_rotation = "free" with numerical IK: the rotation about the tool axis is left to it."""
        return self.spec.tool_rotation == "free" and 5 in self.kin.task_rows and not self.kin.branch_names

    # -- the spindle -------------------------------------------------------------------
    def joint_names_with_spindle(self) -> tuple[str, ...]:
        """The axes and, last, the spindle (a trajectory's columns when the spindle is planned)."""
        return self.joint_names + ((self.spindle.name,) if self.spindle is not None else ())

    def limits_for(self, names) -> JointLimits:
        """The limits of the columns ``names``: the axes, or the axes and the spindle."""
        names = tuple(names)
        if self.spindle is None or names == tuple(self.joint_names) or self.spindle.name not in names:
            return self.limits
        if names != self.joint_names_with_spindle():
            raise MachineError(f"columns {names} are not the machine's joints "
                                               f"{self.joint_names_with_spindle()}", file=self.spec.file)
        a, b = self.limits, self.spindle.limits()
        return JointLimits(*(np.concatenate([getattr(a, f), getattr(b, f)]) for f in
                             ("position", "velocity", "acceleration", "jerk", "torque")))

    # -- dynamics --------------------------------------------------------------------
    def dynamics(self):
        """(pinocchio.Model, TCP frame id) when the machine has a URDF, else None."""
        return None if self._model is None else (self._model, self._tcp_id)

    def inverse_dynamics(self, q, qd, qdd) -> np.ndarray:
        """Joint torques/forces (k, n) by RNEA for states (k, n); needs a URDF.

        With one more column than axes, the last is the spindle: its torque is its inertia about
        its axis times its angular acceleration (it turns on a fixed axis of the headstock or the
        head, which only translates, so nothing else couples into it)."""
        if self._model is None:
            raise MachineError("no URDF: this machine has no dynamic model", file=self.spec.file)
        import pinocchio as pin

        q, qd, qdd = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, qd, qdd))
        n = self.kin.n
        if self.spindle is not None and q.shape[1] == n + 1:
            axes = self.inverse_dynamics(q[:, :n], qd[:, :n], qdd[:, :n])
            return np.concatenate([axes, self.spindle_inertia * qdd[:, n:]], axis=1)
        if not q.shape[0]:
            return np.empty(q.shape)
        # pinocchio's batched RNEA on one thread: pin.rnea for every state, the loop in C++ (half
        # the time of a Python loop); the pool (a copy of the model) is made per call, so that the
        # machine stays picklable
        pool = pin.ModelPool(self._model, 1)
        tau = np.asarray(pin.rneaInParallel(1, pool, q.T, qd.T, qdd.T))  # (n, k); (n,) for one state
        return tau.reshape(q.shape[1], q.shape[0]).T

    def to_dict(self) -> dict:
        """The machine as `nctraj machines --format json` prints it (SI units)."""
        return machine_dict(self)
