"""Compiled step of the recurrent-network sliding-mode controllers (`controllers.rnn_smc`).

`rnn_smc_step` is the performance twin of ``_RNNSMC._step_reference`` after the reference
model: from the feedback (η, η̇) and the reference-model sample (η_R, η̇_R, η̈_R), for every
run b of a batch flattened to one leading axis B, it forms

    e = η − η_R (angles wrapped), ė = η̇ − η̇_R, ∫e += e dt,
    s = K_p e + K_i ∫e + K_d ė                         (integral surface, 000 eq. 26 / 001 eq. 24)
    z = αx + βQ̄ + γȳ, Q = 1/(1 + e^{−z}), F̂₁ = WQ    (the network, 000 eqs. 5–8 / 001 eqs. 3–4)
    Ψ̂ = −ĥ∘s, ĥ, or K∘sat(s/φ)                        (the robust term)
    η̈* = η̈_R + (ṡ* − ṡ₀)/Λ − F̂,  ṡ* the reaching law   (model inversion)
    u = P J_sᵀ M̂_η η̈*,  sat(u)                          (P the allocation matrix)

then advances the network weights (forward Euler of the gradient or Taylor laws), the
context (Q̄, ȳ) ← (Q, F̂₁) and ĥ, all in place, and writes the step's outputs and
diagnostics into the caller's arrays. Every parameter arrives broadcast to (B, ·); the
integer ``mode`` selects the variant (see `MODE`). Nothing is allocated per call: the
workspaces come from the caller. The operation order is the reference's, including the
summation order of ``np.einsum`` (`kernel_ops.dot`) and of ``np.sum`` (pairwise, `_pairwise_sumsq`),
so the kernel reproduces the reference bit for bit for a single run; for a batch the
reference's einsum sums its non-contiguous batched weights in another order, a last-bit
difference (`tests/controllers/test_rnn_smc_kernel.py`).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ..kernel_ops import clip, dot, power, sig, sign, wrap_angle
from ..rotations import _j_apply
from ..vehicle.kernel import inertial_mass

__all__ = ["MODE", "diag_layout", "rnn_smc_step"]

#: positions in the ``mode`` array and their values
MODE = {
    "law": 0,  # 0 gradient (000 eq. 29), 1 Taylor (001 eqs. 29–32)
    "robust": 1,  # 0 Ψ̂ = −ĥ∘s, 1 Ψ̂ = ĥ, 2 Ψ̂ = K∘sat(s/φ)
    "h_rate": 2,  # 0 none, 1 −λ s∘s, 2 −λ s, 3 −Γ|s|^p outside |s| ≤ φ (s = s_paper)
    "reaching": 3,  # 0 −k₁s − k₂ sign(s), 1 −k₁ sig^α(s) − k₂ s
    "freeze": 4,  # 0 none, 1 ĥ, 2 ĥ and the weights
    "bound": 5,  # 0 none, 1 ĥ ∈ [−h̄, 0], 2 ĥ ∈ [−h̄, h̄]
}

def diag_layout(n: int, n_out: int) -> dict[str, slice | int]:
    """Column of each diagnostic in the kernel's ``diag`` array (B, 3n + n_out + 5)."""
    o = 3 * n + n_out
    return {"s": slice(0, n), "h_hat": slice(n, 2 * n), "F_hat": slice(2 * n, 3 * n), "F_hat_network": slice(3 * n, o),
            "saturated": o, "norm_W": o + 1, "norm_alpha": o + 2, "norm_beta": o + 3, "norm_gamma": o + 4}


#: codes of the network-input plan (x_kind)
X_POSE, X_ANGLE, X_SIN, X_COS, X_VELOCITY = 0, 1, 2, 3, 4


@nb.njit(cache=True, inline="always", error_model="numpy")
def _sq(A, k, c):
    v = A[k // c, k % c]
    return v * v


@nb.njit(cache=True, inline="always", error_model="numpy")
def _pairwise_sumsq(A, r, c):
    n = r * c
    if n < 8:
        res = 0.0
        for k in range(n):
            res += _sq(A, k, c)
        return res
    r0, r1, r2, r3 = _sq(A, 0, c), _sq(A, 1, c), _sq(A, 2, c), _sq(A, 3, c)
    r4, r5, r6, r7 = _sq(A, 4, c), _sq(A, 5, c), _sq(A, 6, c), _sq(A, 7, c)
    k = 8
    while k < n - (n % 8):
        r0 += _sq(A, k, c)
        r1 += _sq(A, k + 1, c)
        r2 += _sq(A, k + 2, c)
        r3 += _sq(A, k + 3, c)
        r4 += _sq(A, k + 4, c)
        r5 += _sq(A, k + 5, c)
        r6 += _sq(A, k + 6, c)
        r7 += _sq(A, k + 7, c)
        k += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while k < n:
        res += _sq(A, k, c)
        k += 1
    return res


@nb.njit(cache=True, error_model="numpy")
def rnn_smc_step(
    eta, eta_dot, r_eta, r_eta_dot, r_eta_ddot,  # (B, 6) inputs
    dofs, is_angle, active6, x_kind, x_dof, mode, dt, h_exp, scalar_h, scalar_alpha,  # configuration
    Kp, Ki, Kd, rk1, rk2, ralpha, rates, lam_h, phi, K, h_leak, h_bound, Msym, P, u_min, u_max,  # parameters
    integral, W, alpha, beta, gamma, Q_prev, y_prev, h_hat,  # states (in place)
    u, u_sat, diag,  # outputs
    e, ed, x, z, Q, g, bvec, acc6, M6, R3, Jinv, Y6, Ms, tau_s, eta1, x1, out1,  # workspaces
):
    n = dofs.shape[0]
    n_in = x_kind.shape[0]
    n_h = Q.shape[0]
    n_out = y_prev.shape[1]
    m = u.shape[1]
    # diag columns: s | ĥ used | F̂ | F̂₁ | saturated | ‖W‖, ‖α‖, ‖β‖, ‖γ‖ (`diag_layout`)
    s_out = diag[:, 0:n]
    h_used = diag[:, n : 2 * n]
    F_hat = diag[:, 2 * n : 3 * n]
    y_out = diag[:, 3 * n : 3 * n + n_out]
    o = 3 * n + n_out
    law, robust, h_mode, reaching = mode[0], mode[1], mode[2], mode[3]
    freeze, bound = mode[4], mode[5]
    for b in range(eta.shape[0]):
        # tracking errors and the integral surface (∫e advanced before s)
        for i in range(n):
            d = dofs[i]
            ei = eta[b, d] - r_eta[b, d]
            if is_angle[i]:
                ei = wrap_angle(ei)
            e[i] = ei
            ed[i] = eta_dot[b, d] - r_eta_dot[b, d]
            integral[b, i] = integral[b, i] + dt * ei
        for i in range(n):
            s_out[b, i] = Kp[b, i] * (e[i] - 0.0) + Ki[b, i] * integral[b, i] + Kd[b, i] * (ed[i] - 0.0)
        # network input, forward pass
        for j in range(n_in):
            d = x_dof[j]
            kind = x_kind[j]
            if kind == X_POSE:
                x[j] = eta[b, d]
            elif kind == X_VELOCITY:
                x[j] = eta_dot[b, d]
            else:
                a_ = wrap_angle(eta[b, d])
                x[j] = a_ if kind == X_ANGLE else (np.sin(a_) if kind == X_SIN else np.cos(a_))
        for j in range(n_h):
            zj = dot(alpha[b, j], x, n_in) + dot(beta[b, j], Q_prev[b], n_h)
            z[j] = zj + dot(gamma[b, j], y_prev[b], n_out)
            Q[j] = 1.0 / (1.0 + np.exp(-z[j]))
        for i in range(n_out):
            y_out[b, i] = dot(W[b, i], Q, n_h)
        # robust term, F̂, reaching law, η̈* − F̂
        for i in range(n):
            si = s_out[b, i]
            if robust == 0:
                psi = -h_hat[b, i] * si
            elif robust == 1:
                psi = h_hat[b, i]
            else:
                psi = K[b, i] * clip(si / phi[b, i], -1.0, 1.0)
            F_hat[b, i] = y_out[b, i] + psi
            if reaching == 0:
                sdot = -rk1[b, i] * si - rk2[b, i] * sign(si)
            else:
                sdot = -rk1[b, i] * sig(si, ralpha[b, i], scalar_alpha) - rk2[b, i] * si
            drift = Kp[b, i] * ed[i] + Ki[b, i] * e[i]
            acc6[i] = (r_eta_ddot[b, dofs[i]] + (sdot - drift) / Kd[b, i]) - F_hat[b, i]
        # model inversion: τ_η = M̂_η η̈*, τ = J_sᵀ τ_η, u = P τ, sat(u)
        for k in range(6):
            eta1[0, k] = eta[b, k] if active6[k] else 0.0
            x1[0, k] = 0.0
        inertial_mass(eta1[0, 3], eta1[0, 4], eta1[0, 5], Msym, R3, Jinv, Y6, M6)
        for i in range(n):
            for j in range(n):
                Ms[i, j] = M6[dofs[i], dofs[j]]
        for i in range(n):
            x1[0, dofs[i]] = dot(Ms[i], acc6, n)
        _j_apply(eta1, x1, out1, True)
        for i in range(n):
            tau_s[i] = out1[0, dofs[i]]
        sat = False
        for k in range(m):
            uk = dot(P[b, k], tau_s, n)
            u[b, k] = uk
            us = clip(uk, u_min[b, k], u_max[b, k])
            u_sat[b, k] = us
            if us != uk:
                sat = True
        diag[b, o] = 1.0 if sat else 0.0
        # adaptation, in the papers' sign s_paper = −s: D Ŵᵀ s, then the weights
        for j in range(n_h):
            dj = Q[j] * (1.0 - Q[j])
            acc = 0.0
            for i in range(n_out):
                acc = acc + W[b, i, j] * -s_out[b, i]
            g[j] = dj * acc
            bvec[j] = Q[j] - dj * z[j] if law == 1 else Q[j]
        if freeze == 2:
            step = (0.0 if sat else 1.0) * dt
        else:
            step = dt
        lw, la, lb, lg = -rates[b, 0], -rates[b, 1], -rates[b, 2], -rates[b, 3]
        for i in range(n_out):
            sp = -s_out[b, i]
            for j in range(n_h):
                W[b, i, j] = W[b, i, j] + step * (lw * (sp * bvec[j]))
        for j in range(n_h):
            gj = g[j]
            for k in range(n_in):
                alpha[b, j, k] = alpha[b, j, k] + step * (la * (gj * x[k]))
            for k in range(n_h):
                beta[b, j, k] = beta[b, j, k] + step * (lb * (gj * Q_prev[b, k]))
            for k in range(n_out):
                gamma[b, j, k] = gamma[b, j, k] + step * (lg * (gj * y_prev[b, k]))
        for j in range(n_h):
            Q_prev[b, j] = Q[j]
        for i in range(n_out):
            y_prev[b, i] = y_out[b, i]
        # robust gain ĥ
        for i in range(n):
            h0 = h_hat[b, i]
            h_used[b, i] = h0
            if h_mode == 0:
                continue
            sp = -s_out[b, i]
            if h_mode == 1:
                hr = -lam_h[b, i] * sp * sp
            elif h_mode == 2:
                hr = -lam_h[b, i] * sp
            else:
                a_ = abs(sp)
                hr = -lam_h[b, i] * power(a_, h_exp[b, i], scalar_h) if a_ > phi[b, i] else 0.0
            hr = hr - h_leak[b, i] * h0
            if freeze != 0 and sat:
                hr = 0.0
            h = h0 + dt * hr
            if bound == 1:
                h = clip(h, -h_bound[b, i], 0.0)
            elif bound == 2:
                h = clip(h, -h_bound[b, i], h_bound[b, i])
            h_hat[b, i] = h
        diag[b, o + 1] = np.sqrt(_pairwise_sumsq(W[b], n_out, n_h))
        diag[b, o + 2] = np.sqrt(_pairwise_sumsq(alpha[b], n_h, n_in))
        diag[b, o + 3] = np.sqrt(_pairwise_sumsq(beta[b], n_h, n_h))
        diag[b, o + 4] = np.sqrt(_pairwise_sumsq(gamma[b], n_h, n_out))
