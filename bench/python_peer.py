"""The J design of the paper's example written with numpy, scipy and nlopt
only: the peer that bench/python.py measures sfd's Python package against.

It follows the method as docs/method.md states it, without sfd: K1 from the
frequencies, the n + m poles of the error system as search variables (radius
at most rho_max by construction), COBYLA from 8 seeded starts, J on frequency
grids, gains by pole placement (scipy.signal.place_poles) at the end (run by
bench/python.py, which referees it with sfd: the certified J of its gains, J*). Two ways
to get J from poles:
  filter      the one-output identity ‖Gd‖ = |R(z)| ‖Gyd*‖ (R from poles and zeros): cheap;
  statespace  realise the gains at every evaluation and sweep the error system: what one
              writes from the state-space equations alone."""

from __future__ import annotations

import nlopt
import numpy as np
from scipy.signal import place_poles


def zero_assignment_K1(frequencies, dt):
    blocks = []
    for w in frequencies:
        c, s = np.cos(w * dt), np.sin(w * dt)
        blocks.append(np.array([[c, -s], [s, c]]))
    m = 2 * len(blocks)
    K1 = np.zeros((m, m))
    for i, b in enumerate(blocks):
        K1[2 * i:2 * i + 2, 2 * i:2 * i + 2] = b
    return K1


def poles_from_parameters(x, count, rho):
    p = []
    for i in range(0, 2 * (count // 2), 2):
        c, t = x[i], x[i + 1]
        if t >= 0:
            w = t * np.sqrt(max(0.0, rho * rho - c * c))
            p += [complex(c, w), complex(c, -w)]
        else:
            w = -t * (rho - abs(c))
            p += [c + w, c - w]
    if count % 2:
        p.append(x[-1])
    return np.array(p, dtype=complex)


def frobenius_response(A, B, C, D, z):
    """‖C (zI − A)⁻¹ B + D‖_F at every z (batched solves)."""
    n = A.shape[0]
    M = z[:, None, None] * np.eye(n)[None] - A[None]
    X = np.linalg.solve(M, np.broadcast_to(B, (len(z),) + B.shape))
    G = C[None] @ X + D[None]
    return np.sqrt(np.sum(np.abs(G) ** 2, axis=(1, 2)))


class PeerDesign:
    def __init__(self, model, dt, frequencies, fault_band=(0.0, 1.0), rho_max=0.999, grid=4000, seed=1):
        self.Al, self.B, self.C = model.Al, model.B, model.C
        self.Bd, self.Dd, self.Bf, self.Df = model.Bd, model.Dd, model.Bf, model.Df
        self.dt, self.rho = dt, rho_max
        self.K1 = zero_assignment_K1(frequencies, dt)
        n, m = self.Al.shape[0], self.K1.shape[0]
        self.count = n + m
        wd = np.linspace(0.0, np.pi / dt, grid)
        wf = np.linspace(*fault_band, grid)
        self.zd, self.zf = np.exp(1j * wd * dt), np.exp(1j * wf * dt)
        self.gd = frobenius_response(self.Al, self.Bd, self.C, self.Dd, self.zd)
        self.gf = frobenius_response(self.Al, self.Bf, self.C, self.Df, self.zf)
        self.zeros = np.concatenate([np.linalg.eigvals(self.Al), np.linalg.eigvals(self.K1)])
        rng = np.random.default_rng(seed)
        self.K3 = 0.1 * rng.standard_normal((n, m))
        self.A0 = np.block([[self.Al, -self.K3], [np.zeros((m, n)), self.K1]])
        self.C0 = np.hstack([self.C, np.zeros((self.C.shape[0], m))])
        self.evaluations = 0

    def gains(self, poles):
        L = place_poles(self.A0.T, self.C0.T, poles).gain_matrix.T  # Ã = A0 − L C0, L = [K4; −K2]
        n = self.Al.shape[0]
        return L[:n], -L[n:]  # K4, K2

    def J_filter(self, poles):
        def R(z):
            return np.prod(np.abs(z[:, None] - self.zeros[None]), axis=1) / np.prod(np.abs(z[:, None] - poles[None]), axis=1)
        return np.max(R(self.zd) * self.gd) / np.min(R(self.zf) * self.gf)

    def J_statespace(self, poles):
        K4, K2 = self.gains(poles)
        n, m = self.Al.shape[0], self.K1.shape[0]
        A = np.block([[self.Al - K4 @ self.C, -self.K3], [K2 @ self.C, self.K1]])
        Ct = np.hstack([self.C, np.zeros((self.C.shape[0], m))])
        Bd = np.vstack([self.Bd - K4 @ self.Dd, K2 @ self.Dd])
        Bf = np.vstack([self.Bf - K4 @ self.Df, K2 @ self.Df])
        return (np.max(frobenius_response(A, Bd, Ct, self.Dd, self.zd))
                / np.min(frobenius_response(A, Bf, Ct, self.Df, self.zf)))

    def run(self, how="filter", starts=8, max_evaluations=3000, seed=1):
        J = self.J_filter if how == "filter" else self.J_statespace
        dim = self.count
        lower = [(-self.rho if i % 2 == 0 or i == dim - 1 else -1.0) for i in range(dim)]
        upper = [(self.rho if i % 2 == 0 or i == dim - 1 else 1.0) for i in range(dim)]

        best = [np.inf, None]  # over all starts; kept here, since nlopt raises on roundoff

        def objective(x, grad):
            self.evaluations += 1
            try:
                v = float(J(poles_from_parameters(x, dim, self.rho)))
            except (np.linalg.LinAlgError, ValueError):
                return 1e300
            if v < best[0]:
                best[0], best[1] = v, np.array(x)
            return v

        rng = np.random.default_rng(seed)
        for _ in range(starts):
            opt = nlopt.opt(nlopt.LN_COBYLA, dim)
            opt.set_lower_bounds(lower)
            opt.set_upper_bounds(upper)
            opt.set_min_objective(objective)
            opt.set_maxeval(max_evaluations)
            opt.set_xtol_rel(1e-7)
            try:
                opt.optimize(rng.uniform(lower, upper))
            except nlopt.RoundoffLimited:
                pass
        poles = poles_from_parameters(best[1], dim, self.rho)
        K4, K2 = self.gains(poles)
        return best[0], self.K1, K2, self.K3, K4

