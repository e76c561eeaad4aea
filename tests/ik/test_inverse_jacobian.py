"""ik.inverse_jacobian: one Jacobian shared by every via point (a Cartesian machine) is inverted
once, with the bits of the batched computation it stands for."""
import numpy as np
import pytest

from ik import inverse_jacobian as ij


def _batched(J):
    """damped_pinv's batch path itself (the shared-matrix shortcut off): each matrix alone."""
    k, m, n = J.shape
    if m != n:
        return ij._svd_pinv(J, ij.EPSILON, ij.LAMBDA_MAX)
    lam = np.linalg.eigvalsh(np.swapaxes(J, 1, 2) @ J)[:, 0]
    sigma = np.sqrt(np.maximum(lam, 0.0))
    regular = sigma > ij.EPSILON * (1.0 + 1e-6)
    Jp = np.empty((k, n, m))
    Jp[regular] = np.linalg.inv(J[regular])
    if (~regular).any():
        Jp[~regular], sigma[~regular] = ij._svd_pinv(J[~regular], ij.EPSILON, ij.LAMBDA_MAX)
    return Jp, sigma


@pytest.mark.parametrize("shape, scale", [((3, 3), 1.0), ((6, 6), 1.0), ((3, 3), 1e-3), ((5, 6), 1.0)])
def test_a_shared_jacobian_gives_the_batch_bits(shape, scale):
    """Regular, near-singular (damped, scale 1e-3 puts sigma_min under EPSILON) and redundant."""
    rng = np.random.default_rng(3)
    J = np.tile(rng.normal(size=shape) * scale, (5000, 1, 1))
    Jp, sigma = ij.damped_pinv(J)
    want_Jp, want_sigma = _batched(J)
    assert Jp.shape == want_Jp.shape and Jp.tobytes() == want_Jp.tobytes()
    assert sigma.tobytes() == want_sigma.tobytes()
    V = rng.normal(size=(5000, shape[0]))
    dq, s, steps = ij.rates_and_steps(J, V, np.diff(V, axis=0))
    assert dq.tobytes() == np.einsum("knm,km->kn", want_Jp, V).tobytes() and s.tobytes() == want_sigma.tobytes()


def test_jacobians_that_differ_anywhere_take_the_batch():
    rng = np.random.default_rng(4)
    J = np.tile(rng.normal(size=(3, 3)), (100, 1, 1))
    J[57, 1, 2] += 1e-15
    Jp, sigma = ij.damped_pinv(J)
    assert Jp.flags.writeable and Jp.tobytes() == _batched(J)[0].tobytes()
