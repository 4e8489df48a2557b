"""Kriging surrogate: agreement with SMT, leave-one-out formula, accuracy on Branin."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from scipy.linalg import cho_factor, cho_solve

from railwear.errors import InputError
from railwear.study.evaluators import branin
from railwear.study.sampling import full_grid, latin_hypercube, scale
from railwear.study.surrogate import NUGGET, KrigingModel, rmse_map

LO = np.array([-5.0, 0.0])
HI = np.array([10.0, 15.0])


def _roundoff_bound(m: KrigingModel, x: np.ndarray) -> np.ndarray:
    """Worst-case floating-point difference between two evaluations of the same predictor
    y_mean + y_std (beta + sum_i r_i gamma_i), r_i = exp(-d2_i), at points ``x`` [physical].

    Forward error analysis (Higham 2002, Accuracy and Stability of Numerical Algorithms, 2nd
    ed., eq. 3.5 and Lemma 3.1, gamma_k = k u / (1 - k u)): the (n+1)-term sum errs by at most
    gamma_(n+1) sum |r_i gamma_i|; each r_i errs relatively by the absolute error of its
    exponent d2_i, at most gamma_(d+3) (|z|^2 + 2|z|.|t_i| + |t_i|^2) for the expanded form
    (z, t_i the theta-scaled standardised points) plus u for exp. SMT's own evaluation
    (differences first) errs by less, so twice this bounds the difference of the two. SMT
    guarantees no accuracy of its own: on an interpolating fit R is ill-conditioned and gamma
    ~1e8 (test below), so the bound, not a fixed fraction of the range, is the tolerance."""
    zt, zt2, gamma, _, _, y_std = m._prepared()
    z = m._standardised(m._unit(x)) * np.sqrt(m.theta)
    d2 = np.maximum(np.sum(z**2, axis=1)[:, None] - 2.0 * z @ zt.T + zt2[None, :], 0.0)
    r = np.exp(-d2)
    u = np.finfo(float).eps / 2.0
    gk = lambda k: k * u / (1.0 - k * u)  # noqa: E731
    n, d = zt.shape
    big = np.sum(z**2, axis=1)[:, None] + 2.0 * np.abs(z) @ np.abs(zt).T + zt2[None, :]
    dr = r * (gk(d + 3) * big + u)
    return 2.0 * y_std * (gk(n + 1) * (r @ np.abs(gamma)) + dr @ np.abs(gamma))


def _theta_scaled(m: KrigingModel, factor: float) -> KrigingModel:
    """A copy of ``m`` whose fitted theta is multiplied by ``factor`` (a wrong predictor)."""
    bad = KrigingModel(**{**m.__dict__, "_cache": None})
    bad.smt = copy.copy(m.smt)
    bad.smt.optimal_theta = np.asarray(m.smt.optimal_theta) * factor
    return bad


def _branin_data(levels: int):
    x = scale(full_grid([levels, levels]), LO, HI)
    return x, np.array([branin(*p) for p in x])


@pytest.fixture(scope="module")
def branin11():
    x, y = _branin_data(11)
    return KrigingModel.fit("f", x, y, LO, HI)


def test_numpy_predictor_equals_smt(branin11):
    """Our beta + r^T gamma equals SMT's predict_values within the rounding bound of that
    sum (``_roundoff_bound``: gamma is large on an ill-conditioned R, cond ~1e15). The bound
    is a worst case over signs, so here a 1e-5 relative change of theta is what breaks it
    (measured 3.6x the bound; 1e-6 gives 0.36x); the well-conditioned case below is sharp."""
    xt = np.random.default_rng(5).random((500, 2)) * (HI - LO) + LO
    d = np.abs(branin11.predict(xt) - branin11.predict_smt(xt))
    assert np.all(d <= _roundoff_bound(branin11, xt))
    assert np.max(d) <= 1e-4 * np.ptp(branin11.y)  # and the bound itself is small
    d_bad = np.abs(_theta_scaled(branin11, 1.0 + 1e-5).predict(xt) - branin11.predict_smt(xt))
    assert np.any(d_bad > _roundoff_bound(branin11, xt))


def test_branin_held_out_error_small(branin11):
    """11 x 11 grid of Branin: RMSE on 2000 random points below 0.1 % of the range.
    ([SMT] KRG: measured RMSE 2.6e-4 with 100 LHS points, range ~300; a 121-point
    grid is a little denser; measured here 3.8e-3 / 307 = 1.2e-5 relative, 0.1 % leaves margin
    for other SMT versions.)"""
    xt = np.random.default_rng(123).random((2000, 2)) * (HI - LO) + LO
    e = branin11.predict(xt) - np.array([branin(*p) for p in xt])
    assert np.sqrt(np.mean(e**2)) < 1e-3 * np.ptp(branin11.y)


def test_loo_closed_form_equals_refitting_without_each_point():
    """Dubrule's closed form vs. explicitly dropping each point and predicting it (same theta,
    GLS constant trend re-estimated). A well-conditioned case (cond(R) ~1e7) so that the
    explicit solves are accurate; tolerance 1e-9 of the data range."""
    x = latin_hypercube(30, 2, seed=3)
    y = np.sin(6 * x[:, 0]) * np.cos(4 * x[:, 1]) + x[:, 0]
    m = KrigingModel.fit("g", x, y, np.zeros(2), np.ones(2))
    e = m.loo_residuals()
    xs = m._standardised(m.x_unit)
    brute = []
    for i in range(len(y)):
        k = np.arange(len(y)) != i
        a = xs[k]
        R = np.exp(-((a[:, None] - a[None]) ** 2) @ m.theta) + NUGGET * np.eye(len(a))
        r = np.exp(-((a - xs[i]) ** 2) @ m.theta)
        c = cho_factor(R)
        w = cho_solve(c, np.ones(len(a)))
        beta = (w @ y[k]) / w.sum()
        brute.append(y[i] - (beta + r @ cho_solve(c, y[k] - beta)))
    assert np.max(np.abs(e - np.array(brute))) < 1e-9 * np.ptp(y)
    assert m.loo_rmse() == pytest.approx(np.sqrt(np.mean(np.array(brute) ** 2)), rel=1e-6)


def test_mse_vanishes_at_sites_and_grows_away(branin11):
    """Interpolating Kriging: MSE ~0 at the design sites (nugget-level), positive between them,
    largest RMSE not at a site (study Fig. 12: errors between points, larger at the edges)."""
    assert np.max(branin11.mse(scale(full_grid([11, 11]), LO, HI))) < 1e-6
    mid = np.array([[-5 + 0.75, 0.75]])  # centre of a grid cell
    assert branin11.mse(mid)[0] > 1e-6
    axes, z = rmse_map(branin11, 41)
    assert z.shape == (41, 41) and np.all(z >= 0)


def test_constant_response_gets_an_exact_constant_model():
    x = latin_hypercube(10, 2, seed=1)
    m = KrigingModel.fit("limit", x, np.full(10, 74.9), np.zeros(2), np.ones(2))
    assert m.constant == 74.9
    assert np.all(m.predict(np.array([[0.3, 0.9]])) == 74.9)
    assert np.all(m.loo_residuals() == 0) and np.all(m.mse(x) == 0)


def test_bad_training_sets():
    x = np.array([[0.1, 0.2], [0.1, 0.2], [0.5, 0.5]])
    with pytest.raises(InputError, match="surrogate f: repeated design sites"):
        KrigingModel.fit("f", x, np.array([1.0, 2.0, 3.0]), np.zeros(2), np.ones(2))
    with pytest.raises(InputError, match="surrogate f: at least 2 finished cases"):
        KrigingModel.fit("f", x[:1], np.array([1.0]), np.zeros(2), np.ones(2))


@pytest.mark.parametrize("eval_noise", [False, True])
def test_correlation_matrix_is_smts(eval_noise):
    """Our R (correlation + (nugget + noise) I) is the matrix of SMT's fit: SMT's gamma solves
    R gamma = y_s - beta (standardised units) with a residual below 1e-6 of |y_s - beta|
    (a backward-error check: gamma itself is ~1e7 without noise, R being ill-conditioned);
    the NumPy predictor equals SMT's within the rounding bound of its sum, which is 1e-9 of the
    range with a noise estimate (R well conditioned) and up to 1e-4 without."""
    rng = np.random.default_rng(2)
    x = latin_hypercube(40, 2, seed=5)
    y = np.sin(5 * x[:, 0]) + x[:, 1] + (0.05 * rng.standard_normal(40) if eval_noise else 0)
    m = KrigingModel.fit("g", x, y, np.zeros(2), np.ones(2), eval_noise=eval_noise)
    assert (m.noise > 0) == eval_noise
    ys = (y - float(np.ravel(m.smt.y_mean)[0])) / float(np.ravel(m.smt.y_std)[0])
    beta = float(np.ravel(m.smt.optimal_par["beta"])[0])
    ref = np.ravel(m.smt.optimal_par["gamma"])
    resid = m.correlation_matrix() @ ref - (ys - beta)
    assert np.linalg.norm(resid) <= 1e-6 * np.linalg.norm(ys - beta)
    xt = np.random.default_rng(3).random((200, 2))
    d = np.abs(m.predict(xt) - m.predict_smt(xt))
    bound = _roundoff_bound(m, xt)
    assert np.all(d <= bound)
    # sharp where R is well conditioned (with noise, |gamma| ~1e3): 1e-9 of the range
    assert np.max(bound) <= (1e-9 if eval_noise else 1e-4) * np.ptp(y)
    if eval_noise:  # there a 1e-9 relative change of theta breaks the bound (measured 72x)
        d_bad = np.abs(_theta_scaled(m, 1.0 + 1e-9).predict(xt) - m.predict_smt(xt))
        assert np.any(d_bad > bound)
    if eval_noise:  # smoothing: the model no longer passes through the noisy data
        assert np.max(np.abs(m.predict(x) - y)) > 1e-3
