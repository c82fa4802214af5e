"""Extension of the liquid velocity into the gas (liquid-only free-surface model).

The projection determines the velocity on fluid faces only (faces next to a liquid
cell). Geometric VOF advection of the surface cells, and the momentum stencils next to
the surface, also need velocities on nearby gas faces: they are filled layer by layer,
each unknown face taking the mean of its already known neighbours on the same staggered
grid (a discrete constant extension along the surface normal, as in the ghost-fluid /
level-set literature, e.g. Gibou et al., J. Comput. Phys. 176, 2002). Faces further than
``layers`` from the liquid are set to zero. Wall faces stay zero and are not used.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from .kernel import parallel_kernel


@parallel_kernel(cache=True)
def extrapolate(
    d: int,
    q: np.ndarray,
    mask: np.ndarray,
    afrac: np.ndarray,
    k0: np.ndarray,
    k1: np.ndarray,
    layers: int,
) -> None:
    """Fill the non-fluid open faces of component d (q in place). k0, k1: int8 scratch of
    q's shape."""
    n0, n1, n2 = q.shape
    nd = q.shape[d] - 1
    for a_ in prange(n0):
        a = np.int64(a_)
        for b in range(n1):
            for c in range(n2):
                k0[a, b, c] = mask[a, b, c]
    for layer in range(layers):
        src, dst = (k0, k1) if layer % 2 == 0 else (k1, k0)  # the known faces before / after it
        for a_ in prange(n0):
            a = np.int64(a_)
            for b in range(n1):
                for c in range(n2):
                    if src[a, b, c]:
                        dst[a, b, c] = 1
                        continue
                    ia = a if d == 0 else (b if d == 1 else c)
                    if ia == 0 or ia == nd or afrac[a, b, c] <= 0.0:
                        dst[a, b, c] = 0
                        continue
                    s = 0.0
                    m = 0
                    if a > 0 and src[a - 1, b, c]:
                        s += q[a - 1, b, c]
                        m += 1
                    if a < n0 - 1 and src[a + 1, b, c]:
                        s += q[a + 1, b, c]
                        m += 1
                    if b > 0 and src[a, b - 1, c]:
                        s += q[a, b - 1, c]
                        m += 1
                    if b < n1 - 1 and src[a, b + 1, c]:
                        s += q[a, b + 1, c]
                        m += 1
                    if c > 0 and src[a, b, c - 1]:
                        s += q[a, b, c - 1]
                        m += 1
                    if c < n2 - 1 and src[a, b, c + 1]:
                        s += q[a, b, c + 1]
                        m += 1
                    if m > 0:
                        q[a, b, c] = s / m
                        dst[a, b, c] = 1
                    else:
                        dst[a, b, c] = 0
    known = k1 if layers % 2 == 1 else k0  # the last layer's dst
    for a_ in prange(n0):
        a = np.int64(a_)
        for b in range(n1):
            for c in range(n2):
                if not known[a, b, c]:
                    q[a, b, c] = 0.0
