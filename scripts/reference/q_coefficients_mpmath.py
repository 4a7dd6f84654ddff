#!/usr/bin/env python3
"""High-precision reference values for the coefficients of Barfoot's Q block.

The SE(3) left Jacobian's upper-right block Q(rho, phi) (pose-belief
`se3.rs::q_matrix`, docs/derivations/se3.md) uses

    a = (theta - sin theta) / theta^3
    b = (theta^2 + 2 cos theta - 2) / (2 theta^4)
    c = (2 theta - 3 sin theta + theta cos theta) / (2 theta^5)

This script evaluates them with mpmath at 60 significant digits for the test
`se3::tests::q_coefficients_match_mpmath_reference`. The input is the binary64
value theta2 = fl(theta * theta) that the Rust function receives, so the
reference is exact for the code's actual input (theta = sqrt(theta2) in 60-digit
arithmetic). Prints Rust array rows `(theta2, a, b, c)`, each value the binary64
number nearest to the 60-digit one, written with the fewest digits that read
back to it.

With --scan it also prints the worst relative error of the binary64 closed
forms over angle intervals and of the 11-term series below 2 rad (Python's
math.sin/cos are the platform libm, the same functions Rust's std calls): the
measurement behind `Q_SERIES_ANGLE_RAD` and `Q_SERIES_TERMS`.

Usage: q_coefficients_mpmath.py [--scan]
"""

import math
import random
import sys

import mpmath

mpmath.mp.dps = 60

# Angles (rad) at which the Rust test checks the coefficients: the three of the
# issue (1e-3, 1e-2, 0.1, where the old closed form of c lost 9e-11), both sides
# of the series threshold (2 rad) and large angles.
ANGLES = [1e-3, 1e-2, 0.1, 0.3, 1.0, 1.9, 2.1, 3.0, math.pi, 5.0]


def reference(theta2):
    t = mpmath.sqrt(mpmath.mpf(theta2))
    s, c = mpmath.sin(t), mpmath.cos(t)
    return (
        (t - s) / t**3,
        (t**2 + 2 * c - 2) / (2 * t**4),
        (2 * t - 3 * s + t * c) / (2 * t**5),
    )


def closed_forms(theta2):
    """The binary64 closed forms of se3.rs (used above Q_SERIES_ANGLE_RAD; before #17, above 0.1)."""
    theta = math.sqrt(theta2)
    s, co = math.sin(theta), math.cos(theta)
    hs = math.sin(0.5 * theta)
    return (
        (theta - s) / (theta2 * theta),
        (theta2 - 4.0 * hs * hs) / (2.0 * theta2 * theta2),
        (2.0 * theta - 3.0 * s + theta * co) / (2.0 * theta2 * theta2 * theta),
    )


def main():
    print("// (theta2, a, b, c), from scripts/reference/q_coefficients_mpmath.py")
    print(f"// mpmath {mpmath.__version__}, {mpmath.mp.dps} digits")
    for theta in ANGLES:
        theta2 = theta * theta
        a, b, c = reference(theta2)
        row = ", ".join(repr(float(v)) for v in (a, b, c))
        print(f"({theta2!r}, {row}),")
    if "--scan" in sys.argv:
        scan()


def series(theta2, offset, weighted, terms):
    """The binary64 Horner evaluation of the Rust series (se3.rs, Q_SERIES_*)."""
    coefficients = []
    for i in range(terms):
        weight = (i + 1) if weighted else 1
        coefficients.append((-1) ** i * weight / math.factorial(2 * i + offset))
    acc = 0.0
    for c in reversed(coefficients):
        acc = acc * theta2 + c
    return acc


def scan():
    random.seed(1)
    print("worst relative error of the binary64 closed forms (a, b, c):")
    for lo, hi in [(0.1, 0.2), (0.2, 0.5), (0.5, 1.0), (1.0, 1.5), (1.5, 2.0), (2.0, 3.2)]:
        worst = [0.0, 0.0, 0.0]
        for _ in range(400):
            theta2 = random.uniform(lo, hi) ** 2
            ref = reference(theta2)
            got = closed_forms(theta2)
            for i in range(3):
                worst[i] = max(worst[i], float(abs((got[i] - ref[i]) / ref[i])))
        print(f"  theta in [{lo}, {hi}]: " + ", ".join(f"{w:.1e}" for w in worst))
    print("worst relative error of the 11-term series below 2 rad (a, b, c):")
    worst = [0.0, 0.0, 0.0]
    for _ in range(1000):
        theta2 = random.uniform(0.0, 2.0) ** 2
        ref = reference(theta2)
        got = [
            series(theta2, 3, False, 11),
            series(theta2, 4, False, 11),
            series(theta2, 5, True, 11),
        ]
        for i in range(3):
            worst[i] = max(worst[i], float(abs((got[i] - ref[i]) / ref[i])))
    print("  theta in [0, 2]: " + ", ".join(f"{w:.1e}" for w in worst))


if __name__ == "__main__":
    main()
