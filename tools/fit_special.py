#!/usr/bin/python3
"""Fits the float approximations of erfcx and Dawson's integral used by
kernels/shared/special.h (the closed-form integrator on one linear piece) and
prints their coefficients and errors.  Reference values from mpmath at 40
digits; float errors from evaluating the fitted forms in numpy float32 the way
special.h does (Horner, one division).

  erfcx(y) = t exp(P(t)),  t = 2 / (2 + y),  y >= 0        (the form of
      Numerical Recipes' erfcc: the exp(y^2) of erfc cancels exactly, so one
      polynomial covers [0, inf) with a bounded relative error)
  D(x) = x N(u) / M(u),  u = x^2, deg M = deg N + 1, M(0) = 1,  0 <= x <= 50
      (rational: D is ~x near 0 and ~1/(2x) far out; beyond 50 the
      asymptotic series 1/(2x) (1 + 1/(2x^2) + 3/(4x^4)))

Least squares with relative weights, the rational one by Sanathanan-Koerner
iteration.  Usage: tools/fit_special.py [--erfcx-degree 11] [--dawson-degree 7]
"""
import argparse

import mpmath as mp
import numpy as np

mp.mp.dps = 40


def erfcx(y):
    return mp.exp(y * y) * mp.erfc(y)


def dawson(x):
    return mp.sqrt(mp.pi) / 2 * mp.exp(-x * x) * mp.erfi(x)


def horner32(coef, x):
    """sum coef[k] x^k in float32, highest power first (as special.h does)."""
    x = np.float32(x)
    acc = np.zeros_like(x) + np.float32(coef[-1])
    for c in coef[-2::-1]:
        acc = (acc * x + np.float32(c)).astype(np.float32)
    return acc


def fit_erfcx(deg):
    t = 0.5 + 0.5 * np.cos(np.pi * (np.arange(3000) + 0.5) / 3000)
    y = [2 / mp.mpf(x) - 2 for x in t]
    target = np.array([float(mp.log(erfcx(v) / mp.mpf(x))) for v, x in zip(y, t)])
    coef = np.polynomial.polynomial.polyfit(t, target, deg)
    ys = np.concatenate([np.linspace(0, 10, 4001), np.geomspace(10, 1e6, 400)])
    ref = np.array([float(erfcx(mp.mpf(v))) for v in ys])
    t32 = (np.float32(2) / (np.float32(2) + ys.astype(np.float32))).astype(np.float32)
    got = t32 * np.exp(horner32(coef, t32).astype(np.float64))  # exp itself: special.h's, ~1 ulp
    return coef, np.max(np.abs(got / ref - 1))


def fit_dawson(n, iters=40):
    xs = np.concatenate([np.linspace(0, 6, 1500), np.geomspace(6, 2000, 800)[1:]])
    f = np.array([float(dawson(mp.mpf(x)) / mp.mpf(x)) if x > 0 else 1.0 for x in xs])
    u = xs * xs
    q_prev = np.ones_like(u)
    for _ in range(iters):
        a = np.hstack([np.vander(u, n + 1, increasing=True),
                       -(f[:, None] * np.vander(u, n + 2, increasing=True)[:, 1:])])
        w = (1 / (np.abs(f) * np.abs(q_prev)))[:, None]
        c, *_ = np.linalg.lstsq(a * w, f * w[:, 0], rcond=None)
        num, den = c[:n + 1], np.concatenate([[1.0], c[n + 1:]])
        q_prev = np.polyval(den[::-1], u)
    roots = np.roots(den[::-1])
    assert not any(abs(r.imag) < 1e-9 and r.real > 0 for r in roots), "pole on the real axis"
    xt = np.concatenate([np.linspace(1e-4, 8, 16001), np.geomspace(8, 50, 2000)])
    ref = np.array([float(dawson(mp.mpf(x))) for x in xt])
    x32 = xt.astype(np.float32)
    u32 = (x32 * x32).astype(np.float32)
    got = x32 * horner32(num, u32) / horner32(den, u32)
    return num, den, np.max(np.abs(got / ref - 1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--erfcx-degree", type=int, default=11)
    ap.add_argument("--dawson-degree", type=int, default=7)
    a = ap.parse_args()
    coef, err = fit_erfcx(a.erfcx_degree)
    print(f"erfcx: P(t), degree {a.erfcx_degree}, max relative error in float {err:.2e}")
    print("  " + ", ".join(f"{c:.10e}f" for c in coef))
    num, den, err = fit_dawson(a.dawson_degree)
    print(f"dawson: N(u) / M(u), degrees {a.dawson_degree}/{a.dawson_degree + 1}, "
          f"max relative error in float {err:.2e}")
    print("  N: " + ", ".join(f"{c:.10e}f" for c in num))
    print("  M: " + ", ".join(f"{c:.10e}f" for c in den))


if __name__ == "__main__":
    main()
