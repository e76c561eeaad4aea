"""UR-family 6R arms (UR3/5/10/16, any d1 a2 a3 d4 d5 d6 with UR's twists): closed-form IK, all eight branches.

Derivation in DH frames (the same steps as Hawkins, "Analytic inverse kinematics for the
Universal Robots UR-5/UR-10 arms", 2013, written for these frames):
  wrist point p5 = p6 - d6 z6; the joint-2/3/4 axes are z1 = (sin q1, -cos q1, 0), and p5, p6
  sit d4 (and d4 + d6 cos q5) along z1:    q1 = atan2(p5y, p5x) + asin(d4/r) or + pi - asin(d4/r)
                                           q5 = +-acos((p6 . z1 - d4) / d6)
  R16 = R01^T R06 = Rz(phi) Ry(-q5) Rz(q6): q6 from its third row, phi = q2 + q3 + q4 from its
  third column; o4 in frame 1 is planar: q2, q3 of the two-link arm a2, a3, and q4 = phi - q2 - q3.
Branch b = 4 shoulder + 2 wrist + elbow; names say which sign each choice takes.
"""
from __future__ import annotations

import numpy as np

from ik.kinematics.closed_form import ClosedForm
from ik.kinematics.dh import dh_chain, frame_matrix, revolute_jacobian
from ik.kinematics.two_link import two_link_ik
from ik.se3 import inverse, rot, transform

GEOMETRY = ("d1", "a2", "a3", "d4", "d5", "d6")
BRANCHES = tuple(f"shoulder{s}/wrist{w}/elbow{e}" for s in "+-" for w in "+-" for e in "+-")
_SINGULAR = 1e-12


class Kinematics(ClosedForm):
    branch_names = BRANCHES

    def __init__(self, spec, limits, frame=None):
        super().__init__(spec, limits, frame)
        self.d1, self.a2, self.a3, self.d4, self.d5, self.d6 = self.geometry(
            "ur", "shoulder_pan shoulder_lift elbow wrist_1 wrist_2 wrist_3", GEOMETRY)
        self.d = np.array([self.d1, 0, 0, self.d4, self.d5, self.d6])
        self.a = np.array([0, self.a2, self.a3, 0, 0, 0])
        self.alpha = np.array([np.pi / 2, 0, 0, np.pi / 2, -np.pi / 2, 0])
        # the DH base in the URDF base frame (ur_description's base_link is turned by yaw pi)
        self.base_T_dh = transform(rot(2, spec.geometry.get("base_yaw", 0.0))[0])
        self.dh_T_base = inverse(self.base_T_dh)
        self.revolute = np.ones(6, dtype=bool)

    def fk(self, q):
        return self._in_base(frame_matrix(dh_chain(q, self.d, self.a, self.alpha)[-1]))

    def jacobian(self, q):
        return self.fk_jacobian(q)[1]

    def fk_jacobian(self, q):
        chain = dh_chain(q, self.d, self.a, self.alpha)
        J = revolute_jacobian(chain)
        if self._base_is_identity:
            return self._in_base(frame_matrix(chain[-1])), _plus_zero(J)
        R = self.base_T_dh[:3, :3]
        return self.base_T_dh @ frame_matrix(chain[-1]), np.concatenate([R @ J[:, :3], R @ J[:, 3:]], axis=1)

    @property
    def _base_is_identity(self) -> bool:
        return bool(np.array_equal(self.base_T_dh, np.eye(4)))  # (base_yaw 0; -0.0 entries equal 0.0)

    def _in_base(self, T: np.ndarray) -> np.ndarray:
        """base_T_dh @ T; with the identity (base_yaw 0) T + 0.0, the same numbers: every entry of
        the product is a sum of products that starts from +0, the one term 1 x T_ij exact and the
        others (+-0) x T_lj, so it is T_ij, and +0 where T_ij is a zero of either sign."""
        return _plus_zero(T) if self._base_is_identity else self.base_T_dh @ T

    def branch(self, T: np.ndarray, b: int, seed: np.ndarray | None = None) -> np.ndarray:
        """(k, 6) solutions on branch b, nan where the pose has none on it (elementwise, no batched matmuls)."""
        shoulder, wrist, elbow = (b >> 2) & 1, (b >> 1) & 1, b & 1
        if not np.array_equal(self.dh_T_base, np.eye(4)):
            T = self.dh_T_base @ T
        R = T[:, :3, :3]
        px, py, pz = T[:, 0, 3], T[:, 1, 3], T[:, 2, 3]
        with np.errstate(invalid="ignore", divide="ignore"):
            p5x, p5y = px - self.d6 * R[:, 0, 2], py - self.d6 * R[:, 1, 2]
            asn = np.arcsin(self.d4 / np.hypot(p5x, p5y))
            q1 = np.arctan2(p5y, p5x) + (np.pi - asn if shoulder else asn)
            s1, c1 = np.sin(q1), np.cos(q1)
            c5 = (px * s1 - py * c1 - self.d4) / self.d6
            q5 = np.arccos(np.clip(c5, -1.0, 1.0)) * (-1.0 if wrist else 1.0)
            q5 = np.where(np.abs(c5) > 1.0 + 1e-12, np.nan, q5)
            s5 = np.sin(q5)
            # R16 = R01^T R06, R01 = Rz(q1) Rx(pi/2): its rows are (c1, s1, 0), (0, 0, 1), (s1, -c1, 0)
            r16 = lambda i, j: (c1 * R[:, 0, j] + s1 * R[:, 1, j]) if i == 0 else (  # noqa: E731
                R[:, 2, j] if i == 1 else s1 * R[:, 0, j] - c1 * R[:, 1, j])
            regular = np.abs(s5) > _SINGULAR
            s5r = np.where(regular, s5, 1.0)
            q6 = _fill_forward(np.where(regular, np.arctan2(-r16(2, 1) / s5r, r16(2, 0) / s5r), np.nan),
                               0.0 if seed is None else float(seed[5]))
            # on the wrist singularity (z6 parallel to z4) only q4 + q6 or q4 - q6 is fixed:
            # keep the previous point's q6 (the seed's for the first) and take phi from R16 = Rz(phi -+ q6) Ry(-q5)
            c5s = np.sign(np.cos(q5))
            r02, r12 = r16(0, 2), r16(1, 2)
            phi = np.where(regular, np.arctan2(-r12 / s5r, -r02 / s5r),
                           np.arctan2(c5s * r16(1, 0), c5s * r16(0, 0)) - c5s * q6)
            # o4 in frame 1: back from p6 along z6 (d6) and z4 = (sin phi, -cos phi, 0) (d5)
            x = c1 * px + s1 * py - self.d6 * r02 - self.d5 * np.sin(phi)
            y = pz - self.d1 - self.d6 * r12 + self.d5 * np.cos(phi)
            q2, q3 = two_link_ik(x, y, self.a2, self.a3, -1.0 if elbow else 1.0)
            q4 = phi - q2 - q3
        q = np.stack([q1, q2, q3, q4, q5, q6], axis=1)
        return (q + np.pi) % (2 * np.pi) - np.pi

    def branch_of(self, q):
        q = np.atleast_2d(q)
        p5 = dh_chain(q, self.d, self.a, self.alpha)[5][3]
        psi = np.arctan2(p5[1], p5[0])
        shoulder = (np.cos(q[:, 0] - psi) < 0).astype(int)
        wrist = (np.sin(q[:, 4]) < 0).astype(int)
        elbow = (np.sin(q[:, 2]) < 0).astype(int)
        return 4 * shoulder + 2 * wrist + elbow


def _plus_zero(X: np.ndarray) -> np.ndarray:
    """X + 0.0 as a new C-ordered array (the layout a product or a concatenation gives)."""
    out = np.empty(X.shape)
    np.add(X, 0.0, out=out)
    return out


def _fill_forward(x: np.ndarray, first: float) -> np.ndarray:
    """nan entries replaced by the last finite one before them (``first`` before the first one)."""
    ok = ~np.isnan(x)
    if ok.all():
        return x
    idx = np.maximum.accumulate(np.where(ok, np.arange(len(x)), -1))
    return np.where(idx >= 0, x[np.maximum(idx, 0)], first)
