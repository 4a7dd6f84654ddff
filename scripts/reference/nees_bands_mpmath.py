#!/usr/bin/env python3
"""Reference chi-square quantiles for the NEES bands in
crates/nbv-active/tests/it/estimate_update.rs, computed with mpmath at 50 digits,
independently of the crate's own chi_square_quantile.

Run: python3 scripts/reference/nees_bands_mpmath.py
"""
import mpmath as mp

mp.mp.dps = 50


def chi2_quantile(p, k):
    """x with P(chi2_k <= x) = p (regularised lower incomplete gamma)."""
    a = mp.mpf(k) / 2
    f = lambda x: mp.gammainc(a, 0, x / 2, regularized=True) - p
    return mp.findroot(f, mp.mpf(k))


for k in (1200, 1800):
    for p in ("0.0005", "0.9995"):
        print(f"k = {k}, p = {p}: {mp.nstr(chi2_quantile(mp.mpf(p), k), 20)}")
