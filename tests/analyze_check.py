"""sfd-analyze's certified figures against its own error dynamics, evaluated here.

Runs `sfd-analyze CONFIG --summary-json`, then evaluates G(e^{jωT}) = C (zI − A)⁻¹ B + D
of the written error dynamics with plain complex arithmetic (no sfd code, no
library): at the reported frequencies the norms equal the reported values,
and on a dense grid no frequency of the band goes beyond them.

usage: analyze_check.py SFD_ANALYZE CONFIG WORK_DIR
"""

import cmath
import json
import math
import pathlib
import subprocess
import sys


def solve(M, B):
    """X with M X = B by Gaussian elimination with partial pivoting."""
    n = len(M)
    A = [row[:] + b[:] for row, b in zip(M, B)]
    for k in range(n):
        p = max(range(k, n), key=lambda i: abs(A[i][k]))
        A[k], A[p] = A[p], A[k]
        for i in range(k + 1, n):
            f = A[i][k] / A[k][k]
            for j in range(k, len(A[i])):
                A[i][j] -= f * A[k][j]
    X = [[0j] * (len(A[0]) - n) for _ in range(n)]
    for i in reversed(range(n)):
        for c in range(len(X[0])):
            s = A[i][n + c] - sum(A[i][j] * X[j][c] for j in range(i + 1, n))
            X[i][c] = s / A[i][i]
    return X


def frobenius(sys, B, D, w):
    A, C, T = sys["A"], sys["C"], sys["dt"]
    z = cmath.exp(1j * w * T)
    n = len(A)
    M = [[(z if i == j else 0) - A[i][j] for j in range(n)] for i in range(n)]
    X = solve(M, [[complex(v) for v in row] for row in B])
    total = 0.0
    for r in range(len(C)):
        for c in range(len(B[0])):
            g = D[r][c] + sum(C[r][i] * X[i][c] for i in range(n))
            total += abs(g) ** 2
    return math.sqrt(total)


def main():
    analyze, config, work = sys.argv[1], sys.argv[2], pathlib.Path(sys.argv[3])
    work.mkdir(parents=True, exist_ok=True)
    out = work / "analysis.json"
    subprocess.run([analyze, config, "--summary-json", str(out)], check=True, capture_output=True, timeout=120)
    a = json.loads(out.read_text())
    e = a["error_dynamics"]
    T = e["dt"]
    failures = []

    def check(what, ok):
        print(("ok   " if ok else "FAIL ") + what)
        if not ok:
            failures.append(what)

    for key, B, D, band, sign in (("H_inf_F", e["Bd"], e["Dd"], a["disturbance_band"], +1),
                                  ("H_minus_F", e["Bf"], e["Df"], a["fault_band"], -1)):
        rec = a[key]
        check(f"{key} certified", rec["certified"])
        at = frobenius(e, B, D, rec["omega"])
        check(f"{key} = {rec['value']:.12g} is |G| at {rec['omega']:.6g} rad/s ({at:.12g})",
              abs(at - rec["value"]) <= 1e-9 * rec["value"])
        lo, hi = band
        worst = max(sign * frobenius(e, B, D, lo + (hi - lo) * i / 4000) for i in range(4001))
        check(f"{key}: nothing in [{lo:g}, {hi:g}] rad/s beyond it on 4001 points (extreme {sign * worst:.12g})",
              worst <= sign * rec["value"] + 1e-9 * rec["value"])
    check("J = H-inf,F / H-,F", abs(a["J"] - a["H_inf_F"]["value"] / a["H_minus_F"]["value"]) <= 1e-12 * a["J"])
    if a["J_star_bound"] is True:
        check("J >= J*", a["J"] >= a["J_star"]["value"] * (1 - 1e-9))
    rho = max(abs(complex(re, im)) for re, im in a["poles"])
    check("rho is the largest pole modulus", abs(rho - a["rho"]) <= 1e-12)
    if failures:
        raise SystemExit(f"{len(failures)} check(s) failed")


if __name__ == "__main__":
    main()
