"""The recurrent network of seeds 000/001 and its adaptation laws (controllers/rnn.py)."""

from __future__ import annotations

import numpy as np
import pytest

from auvftc.controllers.rnn import (
    RecurrentNetwork,
    RNNWeights,
    check_rate,
    euler_step,
    forward,
    initial_weights,
    gradient_weight_laws,
    taylor_weight_laws,
    robust_gain_rate,
    robust_gain_rate_fractional,
    sigmoid,
)

N_IN, N_H, N_OUT = 4, 6, 3


def _pass(seed=1, scale=1.0):
    rng = np.random.default_rng(seed)
    w = initial_weights(N_IN, N_H, N_OUT, seed=seed)
    x = rng.normal(scale=scale, size=N_IN)
    Q_prev = rng.uniform(size=N_H)
    y_prev = rng.normal(size=N_OUT)
    return w, forward(w, x, Q_prev, y_prev), rng


def test_sigmoid_is_the_logistic_function_and_does_not_overflow():
    z = np.linspace(-30, 30, 121)
    np.testing.assert_allclose(sigmoid(z), 1.0 / (1.0 + np.exp(-z)), rtol=1e-12, atol=1e-300)
    with np.errstate(all="raise"):
        big = sigmoid(np.array([-1e4, 1e4]))
    assert big[0] == 0.0 and big[1] == 1.0


def test_initial_weights_are_seeded_uniform_0_to_half():
    a = initial_weights(N_IN, N_H, N_OUT, seed=7)
    b = initial_weights(N_IN, N_H, N_OUT, seed=7)
    c = initial_weights(N_IN, N_H, N_OUT, seed=8)
    assert [w.shape for w in a] == [(N_OUT, N_H), (N_H, N_IN), (N_H, N_H), (N_H, N_OUT)]
    for wa, wb, wc in zip(a, b, c):
        np.testing.assert_array_equal(wa, wb)
        assert not np.array_equal(wa, wc)
        assert wa.min() >= 0.0 and wa.max() < 0.5
    big = initial_weights(50, 60, 40, seed=0)
    allw = np.concatenate([w.ravel() for w in big])
    assert abs(allw.mean() - 0.25) < 0.01 and allw.min() < 0.01 and allw.max() > 0.49


def test_forward_is_the_elman_output_feedback_network():
    w, p, _ = _pass()
    z = w.alpha @ p.x + w.beta @ p.Q_prev + w.gamma @ p.y_prev  # 000 eq. 5 / 001 eq. 4
    Q = 1.0 / (1.0 + np.exp(-z))
    np.testing.assert_allclose(p.z, z, rtol=1e-14)
    np.testing.assert_allclose(p.Q, Q, rtol=1e-14)
    np.testing.assert_allclose(p.y, w.W @ Q, rtol=1e-14)  # 000 eq. 6
    np.testing.assert_allclose(p.slope, Q * (1 - Q), rtol=1e-14)


def test_forward_and_laws_broadcast_over_a_batch():
    rng = np.random.default_rng(3)
    ws = [initial_weights(N_IN, N_H, N_OUT, seed=k) for k in range(3)]
    wb = RNNWeights(*(np.stack(m) for m in zip(*ws)))
    x, Qp, yp, s = rng.normal(size=(3, N_IN)), rng.uniform(size=(3, N_H)), rng.normal(size=(3, N_OUT)), rng.normal(size=(3, N_OUT))
    lam = np.array([0.1, 0.5, 2.0])
    pb = forward(wb, x, Qp, yp)
    rb = taylor_weight_laws(wb, pb, s, lam, lam, lam, lam)
    for k in range(3):
        pk = forward(ws[k], x[k], Qp[k], yp[k])
        np.testing.assert_allclose(pb.y[k], pk.y, rtol=1e-13)
        rk = taylor_weight_laws(ws[k], pk, s[k], lam[k], lam[k], lam[k], lam[k])
        for a, b in zip(rb, rk):
            np.testing.assert_allclose(a[k], b, rtol=1e-13)


@pytest.mark.parametrize("which", range(4))
def test_gradient_weight_laws_are_gradient_descent_on_s_dot_F_hat(which):
    """θ̇ = −λ_θ ∂(sᵀF̂₁)/∂θ for each of W, α, β, γ (context exogenous): checked by central differences."""
    w, p, rng = _pass(seed=4)
    s = rng.normal(size=N_OUT)
    lam = [0.3, 0.7, 1.1, 1.9]
    rates = gradient_weight_laws(w, p, s, *lam)
    theta = w[which]
    grad = np.zeros_like(theta)
    h = 1e-6
    for idx in np.ndindex(*theta.shape):
        for sgn in (1, -1):
            th = theta.copy()
            th[idx] += sgn * h
            wp = w._replace(**{RNNWeights._fields[which]: th})
            grad[idx] += sgn * s @ forward(wp, p.x, p.Q_prev, p.y_prev).y / (2 * h)
    np.testing.assert_allclose(rates[which], -lam[which] * grad, rtol=1e-6, atol=1e-10)
    # the prescribed sign: a small Euler step lowers sᵀF̂₁ (to first order by −λ‖∇‖² dt)
    dt = 1e-4
    w2 = euler_step(w, rates._replace(**{f: np.zeros_like(r) for f, r in zip(RNNWeights._fields, rates) if f != RNNWeights._fields[which]}), dt)
    change = s @ forward(w2, p.x, p.Q_prev, p.y_prev).y - s @ p.y
    assert change < 0
    assert change == pytest.approx(-lam[which] * np.sum(grad**2) * dt, rel=1e-3)


def test_taylor_weight_laws_output_law_uses_the_taylor_bracket_and_shares_the_hidden_laws():
    w, p, rng = _pass(seed=5)
    s = rng.normal(size=N_OUT)
    r1 = taylor_weight_laws(w, p, s, 0.5, 0.6, 0.7, 0.8)
    r0 = gradient_weight_laws(w, p, s, 0.5, 0.6, 0.7, 0.8)
    D = p.Q * (1 - p.Q)
    bracket = p.Q - D * (w.alpha @ p.x + w.beta @ p.Q_prev + w.gamma @ p.y_prev)  # 001 eq. 7
    np.testing.assert_allclose(r1.W, -0.5 * np.outer(s, bracket), rtol=1e-13)  # 001 eq. 29 (transposed storage)
    g = D * (w.W.T @ s)
    np.testing.assert_allclose(r1.alpha, -0.6 * np.outer(g, p.x), rtol=1e-13)  # (30)
    np.testing.assert_allclose(r1.beta, -0.7 * np.outer(g, p.Q_prev), rtol=1e-13)  # (31)
    np.testing.assert_allclose(r1.gamma, -0.8 * np.outer(g, p.y_prev), rtol=1e-13)  # (32)
    for a, b in zip(r1[1:], r0[1:]):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("law", ["gradient", "taylor"])
def test_laws_make_the_lyapunov_function_non_increasing(law):
    """On the linearised error model F − F̂₁ = W̃b + ŴD(α̃x + β̃Q̄ + γ̃ȳ) (000 eq. 10 / 001 eq. 7),
    ṡ = −k s − (F − F̂₁) with the laws gives V̇ = −k sᵀs for V = ½sᵀs + Σ ½tr(θ̃ᵀθ̃)/λ_θ (000 eq. 30)."""
    rng = np.random.default_rng(11)
    lam = np.array([0.5, 0.8, 0.3, 0.6])
    k, dt = 2.0, 1e-4
    star = initial_weights(N_IN, N_H, N_OUT, seed=21)
    w = initial_weights(N_IN, N_H, N_OUT, seed=22)
    s = rng.normal(size=N_OUT)
    Qp, yp = rng.uniform(size=N_H), rng.normal(size=N_OUT)
    V = []
    fn = gradient_weight_laws if law == "gradient" else taylor_weight_laws
    for i in range(3000):
        x = np.array([np.sin(0.01 * i), np.cos(0.013 * i), 0.3, -0.2])
        p = forward(w, x, Qp, yp)
        til = RNNWeights(*(a - b for a, b in zip(star, w)))
        b = p.Q if law == "gradient" else p.Q - p.slope * p.z
        err = til.W @ b + w.W @ (p.slope * (til.alpha @ x + til.beta @ Qp + til.gamma @ yp))
        V.append(0.5 * s @ s + sum(0.5 * np.sum(t * t) / l for t, l in zip(til, lam)))
        rates = fn(w, p, s, *lam)
        s = s + dt * (-k * s - err)
        w = euler_step(w, rates, dt)
        Qp, yp = p.Q, p.y
    V = np.array(V)
    assert V[-1] < V[0]
    # non-increasing up to the O(dt²) Euler error per step
    assert np.max(np.diff(V)) < 1e-6


def test_robust_gain_laws_signs_and_boundary_layer():
    s = np.array([-0.3, 0.0, 0.005, 0.2])
    rb = robust_gain_rate(s, 5.0, "b")
    np.testing.assert_allclose(rb, -5.0 * s * s)
    assert np.all(rb <= 0)  # ĥ(0) = 0 ⇒ ĥ ≤ 0, non-increasing
    np.testing.assert_allclose(robust_gain_rate(s, 5.0, "a"), -5.0 * s)
    r1 = robust_gain_rate_fractional(s, 150.0, 12 / 5, 0.01)
    np.testing.assert_allclose(r1, [-150 * 0.3**2.4, 0.0, 0.0, -150 * 0.2**2.4])  # frozen inside |s| ≤ φ
    assert np.all(r1 <= 0)
    with pytest.raises(ValueError, match="reading"):
        robust_gain_rate(s, 5.0, "c")


def test_recurrent_network_state_handling():
    net = RecurrentNetwork(N_IN, N_H, N_OUT, seed=3)
    with pytest.raises(RuntimeError):
        net.forward(np.zeros(N_IN))
    net.reset((2,))
    assert net.weights.W.shape == (2, N_OUT, N_H) and net.Q_prev.shape == (2, N_H)
    np.testing.assert_array_equal(net.weights.alpha[1], initial_weights(N_IN, N_H, N_OUT, seed=3).alpha)
    x = np.ones((2, N_IN))
    x_copy = x.copy()
    p1 = net.forward(x)
    p1b = net.forward(x)
    np.testing.assert_array_equal(p1.y, p1b.y)  # forward changes nothing
    np.testing.assert_array_equal(x, x_copy)
    net.commit(p1)
    np.testing.assert_array_equal(net.Q_prev, p1.Q)
    np.testing.assert_array_equal(net.y_prev, p1.y)
    assert not np.array_equal(net.forward(x).y, p1.y)  # the context now feeds back
    rates = gradient_weight_laws(net.weights, p1, np.ones((2, N_OUT)), 1.0, 1.0, 1.0, 1.0)
    before = [w.copy() for w in net.weights]
    net.adapt(rates, 0.1, active=np.array([True, False]))
    for name, b, a in zip(RNNWeights._fields, before, net.weights):
        if name in ("W", "alpha"):  # β̂, γ̂ rates vanish with the zero initial context
            assert not np.array_equal(a[0], b[0])
        np.testing.assert_array_equal(a[1], b[1])  # frozen run
    norms = net.norms()
    np.testing.assert_allclose(norms["norm_W"], np.linalg.norm(net.weights.W, axis=(-2, -1)))
    with pytest.raises(ValueError, match="network inputs"):
        net.forward(np.ones(N_IN + 1))
    net.reset()
    assert net.weights.W.shape == (N_OUT, N_H)
    np.testing.assert_array_equal(net.y_prev, 0.0)


def test_rates_and_sizes_are_validated():
    with pytest.raises(ValueError, match="lambda_W"):
        check_rate(-0.1, "lambda_W")
    assert check_rate(0.5, "x") == 0.5
    with pytest.raises(ValueError, match="n_hidden"):
        initial_weights(4, 0, 3)
