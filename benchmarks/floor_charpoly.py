"""The floor of benchmark (a): expand the characteristic polynomial of the
N-mass chain with sympy's sparse polynomial ring and nothing else.

The chain's matrix M s^2 + B s + K is tridiagonal; its determinant is the
continuant D_i = a_i D_{i-1} - c_{i-1}^2 D_{i-2}."""

import sys

from sympy.polys.domains import ZZ
from sympy.polys.rings import ring


def charpoly(n):
    names = ["s"] + [f"{p}{i}" for i in range(1, n + 1) for p in "mkb"]
    R, *g = ring(",".join(names), ZZ)
    s = g[0]
    m = g[1::3]
    k = g[2::3]
    b = g[3::3]
    # node i joins i+1 through k_i, b_i; the last node joins ground
    def a(i):
        d = m[i] * s ** 2 + b[i] * s + k[i]
        if i > 0:
            d += b[i - 1] * s + k[i - 1]
        return d

    prev, cur = R.one, a(0)
    for i in range(1, n):
        c = b[i - 1] * s + k[i - 1]
        prev, cur = cur, a(i) * cur - c ** 2 * prev
    return cur


if __name__ == "__main__":
    p = charpoly(int(sys.argv[1]))
    print(len(p), "terms")
