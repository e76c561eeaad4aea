"""planner.hermite's in-place piece coefficients are B&M 2008 §2.1's cubic and quintic of
planner.interp.point_to_point, bit for bit, every chunk and every zero-length piece."""
import numpy as np
import pytest

from planner import hermite
from planner.hermite import piece_coefficients
from planner.interp.point_to_point import cubic_coefficients, quintic_coefficients


@pytest.mark.parametrize("quintic", [True, False])
@pytest.mark.parametrize("P,n", [(1, 1), (9, 3), (5000, 6)])
def test_piece_coefficients_are_the_point_to_point_formulas_bit_for_bit(monkeypatch, quintic, P, n):
    monkeypatch.setattr(hermite, "CHUNK", 1024)  # several chunks, one with zero-length pieces, one without
    rng = np.random.default_rng(P + n)
    T = rng.uniform(1e-5, 1e-2, (P, 1)) * np.exp(rng.uniform(-5, 5, (P, 1)))
    if P > 9:
        T[rng.choice(np.arange(1024, P), 40)] = 0.0
    q, v, a = (rng.normal(size=(P + 1, n)) for _ in range(3))
    acc = (a[:-1], a[1:]) if quintic else ()
    got = piece_coefficients(T, q[:-1], q[1:], v[:-1], v[1:], *acc)
    ok = T[:, 0] > 0
    formula = quintic_coefficients if quintic else cubic_coefficients
    want = np.zeros_like(got)
    want[:, 0] = q[:-1]
    want[ok] = np.moveaxis(formula(q[:-1][ok], q[1:][ok], T[ok], v[:-1][ok], v[1:][ok],
                                   *(x[ok] for x in acc)), 0, 1)
    assert got.tobytes() == want.tobytes()
    # and each piece of a view of the durations (as hermite() passes them) the same
    t = np.concatenate([[0.0], np.cumsum(np.where(ok, T[:, 0], 1e-3))])
    view = np.diff(t)[:, None]
    one = piece_coefficients(view, q[:-1], q[1:], v[:-1], v[1:], *acc)
    each = np.concatenate([piece_coefficients(view[i:i + 1], q[i:i + 1], q[i + 1:i + 2], v[i:i + 1], v[i + 1:i + 2],
                                              *(x[i:i + 1] for x in acc)) for i in range(0, P, max(1, P // 50))])
    assert each.tobytes() == one[::max(1, P // 50)].tobytes()
