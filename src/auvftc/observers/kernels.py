"""Compiled update steps of the position-only velocity observers of seed 001 (numba).

Performance twins of the NumPy updates (kept as ``_update_reference``):

* `asmo_update` — `AdaptiveSlidingModeObserver` (001 eqs. 9–10, 25): one forward-Euler step
  of (η̂, η̇̂, ϖ̂) with the controller's F̂, then the output error at the new measurement;
* `pose_velocity_update` — `_PoseVelocityObserver` with diagonal gains, the shared step of
  `HighGainObserver` (001 eq. 48) and `TerminalSlidingModeObserver` (001 eq. 50):
  η̂ += h(η̇̂ − k₁(Δ₁)), η̇̂ += h(F̂ + Ĝ sat(u) − k₂(Δ₁)), then Δ₁ at the new measurement
  with the estimated angles kept on its 2π branch.

Both take every parameter broadcast to (B, ·), advance the state arrays in place and write
the estimate into the caller's arrays. Ĝ(η) = J_s(η) M̂_s⁻¹B_s is formed as `input_gain`
does (`_input_gain`: the entries of ``np.matmul`` by fused multiply–adds in index order), the
other products in the order NumPy evaluates them (`auvftc.kernel_ops`), so that the kernels
reproduce the references to round-off (`tests/observers/test_*_kernel.py`).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ..kernel_ops import dot, fma, sig, sign, wrap_angle

__all__ = ["asmo_update", "pose_velocity_update"]


@nb.njit(cache=True, inline="always", error_model="numpy")
def _input_gain(eta, b, active6, dofs, Mb, J6, G):
    """G = J_s(η) M̂_s⁻¹B_s (n×m) at row b of eta (B, 6), inactive DOFs of η masked (`observers.base.input_gain`)."""
    phi = eta[b, 3] if active6[3] else 0.0
    theta = eta[b, 4] if active6[4] else 0.0
    psi = eta[b, 5] if active6[5] else 0.0
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    tt = np.tan(theta)
    # J = blockdiag(R, T) as rotations.rotation and rotations.euler_rate_matrix write them
    J6[0, 0], J6[0, 1], J6[0, 2] = cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st
    J6[1, 0], J6[1, 1], J6[1, 2] = sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf
    J6[2, 0], J6[2, 1], J6[2, 2] = -st, ct * sf, ct * cf
    J6[3, 3], J6[3, 4], J6[3, 5] = 1.0, sf * tt, cf * tt
    J6[4, 3], J6[4, 4], J6[4, 5] = 0.0, cf, -sf
    J6[5, 3], J6[5, 4], J6[5, 5] = 0.0, sf / ct, cf / ct
    n = dofs.shape[0]
    for i in range(n):
        for j in range(Mb.shape[1]):
            acc = 0.0
            for k in range(n):
                acc = fma(J6[dofs[i], dofs[k]], Mb[k, j], acc)
            G[i, j] = acc


@nb.njit(cache=True, error_model="numpy")
def asmo_update(
    y_prev, y, u, lumped, h,  # (B, 6), (B, 6), (B, m), (B, n), period
    dofs, is_angle, active6, Mb, any_dz, scalar_vt, scalar_a2,  # configuration
    K1, T2, L1, L2, rho2, kappa, alpha_varpi, delta, dz, vartheta, a2,  # parameters (B, n[, n])
    eta_hat, eta_dot_hat, varpi,  # states (B, n), in place; y_prev is set to y
    err, eta6, eta_dot6, v1, v2,  # outputs
    d1, sv, model, J6, G,  # workspaces
):
    """One step of 001 eqs. (9)–(10) in original coordinates (see `AdaptiveSlidingModeObserver._rates`)."""
    n = dofs.shape[0]
    m = u.shape[1]
    for b in range(y.shape[0]):
        for i in range(n):
            e = eta_hat[b, i] - y_prev[b, dofs[i]]
            d1[i] = wrap_angle(e) if is_angle[i] else e
        _input_gain(y_prev, b, active6, dofs, Mb, J6, G)
        for i in range(n):
            model[i] = lumped[b, i] + dot(G[i], u[b], m)
            sv[i] = sig(d1[i], vartheta[b, i], scalar_vt)
        for i in range(n):
            x = d1[i]
            v1[b, i] = dot(K1[b, i], sv, n)
            d = delta[b, i]
            sg = x / (abs(x) + d) if d > 0.0 else sign(x)
            v2[b, i] = rho2[b, i] * sig(x, a2[b, i], scalar_a2) + (alpha_varpi[b, i] + varpi[b, i]) * sg
            ax = abs(x)
            if any_dz and not ax > dz[b, i]:
                ax = 0.0
            varpi[b, i] = varpi[b, i] + h * kappa[b, i] * ax
            rate_pos = eta_dot_hat[b, i] - L1[b, i] * x - v1[b, i]
            rate_vel = model[i] - (L2[b, i] + T2[b, i] * L1[b, i]) * x - v2[b, i] - T2[b, i] * v1[b, i]
            eta_hat[b, i] = eta_hat[b, i] + h * rate_pos
            eta_dot_hat[b, i] = eta_dot_hat[b, i] + h * rate_vel
        for k in range(6):
            y_prev[b, k] = y[b, k]
            eta6[b, k] = 0.0
            eta_dot6[b, k] = 0.0
        for i in range(n):
            e = eta_hat[b, i] - y[b, dofs[i]]
            err[b, i] = wrap_angle(e) if is_angle[i] else e
            eta6[b, dofs[i]] = eta_hat[b, i]
            eta_dot6[b, dofs[i]] = eta_dot_hat[b, i]


@nb.njit(cache=True, error_model="numpy")
def pose_velocity_update(
    y_meas, y_state, u, lumped, h,  # (B, 6) new pose, (B, n) pose of the last call, (B, m), (B, n), period
    dofs, is_angle, active6, Mb, kind, scalar_a,  # configuration: kind 0 high-gain, 1 terminal SMO
    a, K1, K2, T2, bgain, cgain,  # exponent and diagonal gains (B, n): k₁ = K₁Δ, k₂ = K₂Δ (+ the terminal terms)
    eta, eta_dot, err,  # states (B, n), in place (err: Δ₁ at the last call); y_state is set to the new pose
    eta6, eta_dot6, diag1, diag2,  # outputs: the estimate (B, 6) and the injections' diagnostics (B, n)
    acc, k1, k2, pose, J6, G,  # workspaces
):
    """One step of `_PoseVelocityObserver.update` with diagonal gains (``lumped`` given, h > 0)."""
    n = dofs.shape[0]
    m = u.shape[1]
    for b in range(y_meas.shape[0]):
        for k in range(6):
            pose[0, k] = 0.0
        for i in range(n):
            pose[0, dofs[i]] = y_state[b, i]
        _input_gain(pose, 0, active6, dofs, Mb, J6, G)
        for i in range(n):
            acc[i] = lumped[b, i] + dot(G[i], u[b], m)
        for i in range(n):
            e = err[b, i]
            if kind == 0:  # high gain: k₁ = (L₁/ε)Δ, k₂ = (L₂/ε²)Δ
                k1[i] = K1[b, i] * e + 0.0
                k2[i] = K2[b, i] * e + 0.0
                diag1[b, i] = -k1[i]
                diag2[b, i] = -k2[i]
            else:  # terminal SMO: v₁ = b sig^a(Δ), v₂ = c sgn(Δ); k₁ = L₁Δ + v₁, k₂ = (L₂ + T₂L₁)Δ + v₂ + T₂v₁
                w1 = bgain[b, i] * sig(e, a[b, i], scalar_a)
                w2 = cgain[b, i] * sign(e)
                k1[i] = (K1[b, i] * e + 0.0) + w1
                k2[i] = (K2[b, i] * e + 0.0) + w2 + (T2[b, i] * w1 + 0.0)
                diag1[b, i] = w1
                diag2[b, i] = w2
        for i in range(n):
            eta[b, i] = eta[b, i] + h * (eta_dot[b, i] - k1[i])
            eta_dot[b, i] = eta_dot[b, i] + h * (acc[i] - k2[i])
        for k in range(6):
            eta6[b, k] = 0.0
            eta_dot6[b, k] = 0.0
        for i in range(n):
            yi = y_meas[b, dofs[i]]
            y_state[b, i] = yi
            e = eta[b, i] - yi
            if is_angle[i]:
                e = wrap_angle(e)
                eta[b, i] = yi + e
            err[b, i] = e
            eta6[b, dofs[i]] = eta[b, i]
            eta_dot6[b, dofs[i]] = eta_dot[b, i]
