"""The compiled reflex tick against the numpy computation it replaces."""
import numpy as np
import pytest

from stsbio.control.delay_buffer import DelayBuffer
from stsbio.control.reflex_kernel import _reflex_tick_py, reflex_tick, to_csr


def test_to_csr_reproduces_the_dense_product():
    rng = np.random.default_rng(0)
    G = rng.standard_normal((7, 11)) * (rng.random((7, 11)) < 0.3)
    G[3] = 0.0                                   # an empty row
    x = rng.standard_normal(11)
    indptr, indices, data = to_csr(G)
    y = np.array([data[indptr[r]:indptr[r + 1]] @ x[indices[indptr[r]:indptr[r + 1]]]
                  for r in range(7)])
    assert indptr[-1] == np.count_nonzero(G)
    np.testing.assert_allclose(y, G @ x, rtol=1e-13, atol=1e-14)


@pytest.mark.parametrize("kernel", [reflex_tick, _reflex_tick_py])
@pytest.mark.parametrize("dt_delay", [0.003, 0.0025])       # exact and interpolated taps
def test_tick_equals_push_read_clip_dot(kernel, dt_delay):
    rng = np.random.default_rng(1)
    nm, nd, dt = 4, 3, 0.001
    n_sig = 3 * nm + 2 * nd
    sig = np.arange(n_sig)
    delays = np.where(sig < 3 * nm, dt_delay, 0.002)
    ref = DelayBuffer(n_sig, delays, dt, sig)
    buf = DelayBuffer(n_sig, delays, dt, sig)
    G = rng.standard_normal((nm + 1, n_sig + 1)) * (rng.random((nm + 1, n_sig + 1)) < 0.5)
    csr = to_csr(G)
    lower = np.r_[np.full(nm, 0.01), -5.0]
    upper = np.r_[np.full(nm, 1.0), 5.0]
    clip = np.array([[nm, 2 * nm]], dtype=np.intp)              # V nonnegative
    order = np.array([2, 0, 3, 1], dtype=np.intp)               # model -> layout columns
    dof = np.array([4, 0, 2], dtype=np.intp)
    act = (np.array([1], dtype=np.intp), np.array([0.5]), np.array([-1.0]),
           np.array([1.0]), np.zeros(3))
    x = np.ones(n_sig + 1)
    for k in range(12):
        sens = rng.standard_normal((3, nm))
        q, u = rng.standard_normal(6), rng.standard_normal(6)
        ref.push(sens[0, order], sens[1, order], sens[2, order], q[dof], u[dof])
        xr = np.ones(n_sig + 1)
        ref.read(out=xr[:-1])
        xr[:nm] -= 0.7
        np.maximum(xr[nm:2 * nm], 0.0, out=xr[nm:2 * nm])
        want = np.minimum(np.maximum(G @ xr, lower), upper)
        head, first = buf.advance()
        out = np.empty(nm + 1)
        kernel(buf._buf, head, first, sens, order, q, u, dof, buf._idx_new, buf._w_new,
               buf._idx_old, buf._w_old, buf.exact, x, 0, nm, 0.7, clip, *csr, lower,
               upper, out, *act)
        np.testing.assert_allclose(out, want, rtol=1e-12, atol=1e-13)
        assert act[4][1] == pytest.approx(min(max(want[nm] * 0.5, -1.0), 1.0), abs=1e-13)
        assert act[4][0] == 0.0 and act[4][2] == 0.0
    assert buf.n_samples == ref.n_samples == 12
