"""Influence kernel of a steadily moving line load on a standard-linear-solid half-plane.

docs/model.md §3.  A unit line load at S gives the surface deflection
U(X) = (2 lam/pi) K(X - S) with

    K(r) = -[ k ln|r| + sum_m w_m int_0^inf e^-q ln|r + V_m q| dq ],

k + sum_m w_m = 1 (one term, w = 1 - k, for the standard linear solid; several
for a Prony series).  With z = r/V and the regular function

    qt(z) = ln|z| + e^z E1(z) + gamma        (principal value for z < 0)

the integral is ln V - gamma + qt(z); additive constants only shift the
approach Delta, so the kernel used here is

    K~(r) = -[ k ln|r| + sum_m w_m qt(r/V_m) ],

and its antiderivative (the response to a uniform element) is

    Kint(r) = -[ phi(r) + sum_m w_m V_m qt(r/V_m) ],   phi(r) = r ln|r| - r,

since d/dr [V qt(r/V)] = e^z E1(z) = qt(z) - ln|z| - gamma, so Kint' = K~ up
to a constant (``tests/test_kernel.py`` checks both against quadrature).  Both stay finite
and free of cancellation for V -> 0 (qt terms vanish: relaxed modulus E0) and
V -> inf (V qt(r/V) -> -r (ln|r/V| + gamma - 1): instantaneous modulus E0/k plus
an additive constant growing like ln V).

The same identity, qt'(z) = e^z E1(z), gives both kernels' derivatives in
ln V from the values already computed (:func:`influence_matrices` with
``speed_derivative``):

    d qt(r/V)/d ln V = -z e^z E1(z),   d [V qt(r/V)]/d ln V = V (qt(z) - z e^z E1(z)).
"""
from __future__ import annotations

import math

import numpy as np
from numpy.polynomial import Polynomial, chebyshev
from scipy import interpolate, linalg, special

EULER_GAMMA = float(np.euler_gamma)

#: |z| below which qt uses its power series, above which the asymptotic series.
_SERIES_LIMIT = 0.5
_ASYMPTOTIC_LIMIT = 40.0
_SERIES_TERMS = 18
#: the power series is cut where its first term left out is below this fraction of its first (:func:`series_terms`)
_SERIES_RTOL = 1e-17
_ASYMPTOTIC_TERMS = 22

_series_coeff = np.array([(-1.0) ** n / (n * math.factorial(n)) for n in range(1, _SERIES_TERMS + 1)])
_asym_coeff = np.array([(-1.0) ** n * math.factorial(n) for n in range(_ASYMPTOTIC_TERMS)])

#: Between the two series, e^z E1(z) comes from piecewise polynomials in ln|z|
#: (scipy.interpolate.PPoly, degree _PIECE_DEGREE on pieces _PIECE_WIDTH wide), each
#: the Chebyshev interpolant of scipy.special's value on its piece, built once:
#: scipy.special costs 100-400 ns a value there and would dominate the assembly of
#: the influence matrices.  Measured |error| < 3e-15 (``tests/test_kernel.py``).
_PIECE_WIDTH = 0.125
_PIECE_DEGREE = 10

#: the influence matrices are assembled in blocks of rows of about this many kernel values, so that the
#: temporaries of each block stay in the cache: 1.6-1.8 times faster at N = 550-1100 than the whole matrix at
#: once, and the same values to the last bit (every block takes the series lengths of the whole matrix,
#: :func:`_whole_matrix_lengths`)
_BLOCK_ENTRIES = 2 ** 15


def _scipy_scaled_exp1(z):
    z = np.asarray(z, dtype=float)
    return np.where(z > 0, np.exp(z) * special.exp1(np.abs(z)), -np.exp(z) * special.expi(np.abs(z)))


def _piecewise_scaled_exp1(sign):
    """PPoly in u = ln|z| of e^z E1(z) for z = sign e^u, 0.5 <= |z| <= 40.

    On each piece [lo, hi]: interpolate at the Chebyshev points of t = 2 (u - lo)/(hi - lo) - 1,
    then re-expand in powers of u - lo (all pieces at once: the pieces are equal, so
    the change of basis is one matrix).
    """
    a, b = math.log(_SERIES_LIMIT), math.log(_ASYMPTOTIC_LIMIT)
    breaks = np.linspace(a, b, math.ceil((b - a) / _PIECE_WIDTH) + 1)
    n = _PIECE_DEGREE + 1
    t = np.cos(math.pi * (np.arange(n) + 0.5) / n)
    lo, hi = breaks[:-1, None], breaks[1:, None]
    values = _scipy_scaled_exp1(sign * np.exp(0.5 * (lo + hi) + 0.5 * (hi - lo) * t))   # (pieces, n)
    in_chebyshev = linalg.solve(chebyshev.chebvander(t, _PIECE_DEGREE), values.T)       # (n, pieces)
    to_power_t = np.array([_padded(chebyshev.cheb2poly(np.eye(n)[j]), n) for j in range(n)])
    scale = 2.0 / (breaks[1] - breaks[0])
    to_power_u = np.array([_padded((Polynomial([-1.0, scale]) ** j).coef, n) for j in range(n)])
    in_u = (to_power_t @ to_power_u).T @ in_chebyshev                                     # (n, pieces)
    return interpolate.PPoly(in_u[::-1], breaks)


def _padded(coefficients, n):
    return np.pad(coefficients, (0, n - coefficients.size))


_PIECES = {1: _piecewise_scaled_exp1(1.0), -1: _piecewise_scaled_exp1(-1.0)}


def _scaled_exp1_mid(z, log_a):
    """e^z E1(z) for 0.5 <= |z| <= 40 from the piecewise polynomials in ln|z|."""
    out = np.empty_like(z)
    positive = z > 0
    out[positive] = _PIECES[1](log_a[positive])
    negative = ~positive
    out[negative] = _PIECES[-1](log_a[negative])
    return out


def scaled_exp1(z):
    """e^z E1(z) for real z != 0, principal value (= -e^z Ei(-z)) for z < 0.

    Evaluated without overflow: the asymptotic series sum (-1)^n n!/z^(n+1)
    for |z| > 40 (error below 1e-16 there), scipy.special otherwise.
    """
    z = np.asarray(z, dtype=float)
    return _qt(z) - np.log(np.abs(z)) - EULER_GAMMA


def _qt(z, lengths=None):
    """qt(z) = ln|z| + e^z E1(z) + gamma for a 1-d array z (no zeros), with the series as long as ``lengths``
    (:func:`series_lengths`) says, by default as those z need."""
    out = np.empty_like(z)
    a = np.abs(z)
    log_a = np.log(a)
    small = a < _SERIES_LIMIT
    large = a > _ASYMPTOTIC_LIMIT
    mid = ~(small | large)
    if small.any():
        everywhere = small.all()  # (at high V every r/V of the mesh is small: no gathering)
        zs = z if everywhere else z[small]
        terms = lengths[0] if lengths else series_terms(float(np.max(a if everywhere else a[small])))
        # e^z E1(z) = -e^z (gamma + ln|z| + S(z)), S(z) = sum_n>=1 (-z)^n/(n n!)
        S = zs * _series_sum(zs, terms)
        out[small] = -np.expm1(zs) * (EULER_GAMMA + (log_a if everywhere else log_a[small])) - np.exp(zs) * S
    if mid.any():
        out[mid] = log_a[mid] + _scaled_exp1_mid(z[mid], log_a[mid]) + EULER_GAMMA
    if large.any():
        inv = 1.0 / z[large]
        terms = lengths[1] if lengths else asymptotic_terms(float(a[large].min()))
        acc = np.full_like(inv, _asym_coeff[terms - 1])
        for c in _asym_coeff[terms - 2::-1]:
            acc *= inv
            acc += c
        out[large] = log_a[large] + EULER_GAMMA + inv * acc
    return out


def series_extremes(a):
    """(the largest of the |z| values ``a`` below _SERIES_LIMIT, or 0; the smallest above _ASYMPTOTIC_LIMIT, or
    inf): what the lengths of the two series depend on (:func:`series_lengths`)."""
    return (float(np.max(a, where=a < _SERIES_LIMIT, initial=0.0)),
            float(np.min(a, where=a > _ASYMPTOTIC_LIMIT, initial=math.inf)))


def series_lengths(largest_small, smallest_large):
    """(terms of the power series, terms of the asymptotic series) for |z| up to ``largest_small`` and from
    ``smallest_large`` on (:func:`series_terms`, :func:`asymptotic_terms`)."""
    return series_terms(largest_small), asymptotic_terms(smallest_large)


def asymptotic_terms(smallest):
    """The terms of the asymptotic series sum (-1)^n n!/z^(n+1) used from |z| = ``smallest`` on: all
    _ASYMPTOTIC_TERMS below |z| = 100, and 12 beyond, which suffice there."""
    return _ASYMPTOTIC_TERMS if smallest < 100.0 else 12


def series_terms(largest):
    """The number of terms of S(z)/z = sum_n>=1 (-z)^(n-1)/(n n!) that reach 1e-17 relative to its first at
    every |z| <= ``largest`` (<= _SERIES_LIMIT): the first term left out, largest^n/((n+1) (n+1)!), is below
    1e-17 (14 terms at |z| = 0.5, 6 at 5e-3)."""
    for n in range(1, _SERIES_TERMS):
        if largest ** n / ((n + 1) * math.factorial(n + 1)) < _SERIES_RTOL:
            return n
    return _SERIES_TERMS


def _series_sum(z, terms):
    """sum_n<=terms (-z)^(n-1)/(n n!) by Horner's rule, in place."""
    acc = np.full_like(z, _series_coeff[terms - 1])
    for c in _series_coeff[terms - 2::-1]:
        acc *= z
        acc += c
    return acc


def qt(z, lengths=None):
    """Regular part qt(z) = ln|z| + e^z E1(z) + gamma of the retarded kernel (the series as long as
    ``lengths`` says, :func:`series_lengths`; by default as these z need).

    qt(z) = O(z ln|z|) as z -> 0 and ln|z| + gamma + 1/z + ... as |z| -> inf.
    """
    z = np.asarray(z, dtype=float)
    return _qt(z.ravel(), lengths).reshape(z.shape)


def _retarded_term(r, log_r, V, derivative=False, lengths=None):
    """(V qt(r/V), qt(r/V)): one retarded term of the element antiderivative and of the kernel, and with
    ``derivative`` their derivatives in ln V as well (module docstring; zero at V = 0 and V = inf).

    The limits are taken up to additive constants and terms linear in r
    (which only add a constant deflection): V = 0 gives (0, ln|r|), the
    relaxed response; V = inf gives (-r (ln|r| + gamma - 1), 0), the
    instantaneous one, dropping the constant r ln V per element.  The second
    is d/dr of the first up to a constant, so the deflection and slope
    matrices stay consistent.
    """
    if V == 0 or math.isinf(V):
        out = (np.zeros_like(r), log_r) if V == 0 else (-r * (log_r + EULER_GAMMA - 1.0), np.zeros_like(r))
        return out + (np.zeros_like(r), np.zeros_like(r)) if derivative else out
    z = r / V
    q = qt(z, lengths)
    if not derivative:
        return V * q, q
    z_scaled_exp1 = z * (q - (log_r - math.log(V)) - EULER_GAMMA)   # z e^z E1(z) = z qt'(z)
    return V * q, q, V * (q - z_scaled_exp1), -z_scaled_exp1


def _kernels(r, material, V, derivative=False, lengths=None):
    """(phi(r) + sum w V qt, k ln|r| + sum w qt) = (-Kint(r), -K~(r)), sharing each qt evaluation; with
    ``derivative`` followed by their derivatives in ln V.  ``lengths``: those of each retarded term's series
    (:func:`series_lengths`), by default as its z need."""
    log_r = np.log(np.abs(r))
    antiderivative = r * log_r - r
    kernel = material.k * log_r
    antiderivative_dlnV = kernel_dlnV = np.zeros_like(r) if derivative else None
    retarded = material.terms(V)
    for (w, Vm), length in zip(retarded, lengths or [None] * len(retarded)):
        terms = _retarded_term(r, log_r, Vm, derivative, length)
        antiderivative = antiderivative + w * terms[0]
        kernel = kernel + w * terms[1]
        if derivative:
            antiderivative_dlnV = antiderivative_dlnV + w * terms[2]
            kernel_dlnV = kernel_dlnV + w * terms[3]
    if derivative:
        return antiderivative, kernel, antiderivative_dlnV, kernel_dlnV
    return antiderivative, kernel


def point_kernel(r, material, V):
    """K~(r) = -[k ln|r| + sum_m w_m qt(r/V_m)]: deflection per unit line load at distance r.

    Equal to the K(r) of docs/model.md §3 = -[ln|r| + (1-k) e^(r/V) E1(r/V)] up to the
    additive constant (1-k)(ln V - gamma).
    """
    return -_kernels(np.asarray(r, dtype=float), material, V)[1]


def element_antiderivative(r, material, V):
    """Kint(r) = -[phi(r) + sum_m w_m V_m qt(r/V_m)], phi(r) = r ln|r| - r.

    The deflection at X of a unit pressure on [a, b] is
    (2 lam/pi) [Kint(X - a) - Kint(X - b)] (docs/model.md §3, g(X)).
    """
    return -_kernels(np.asarray(r, dtype=float), material, V)[0]


def influence_matrices(nodes, boundaries, material, V, speed_derivative=False):
    """Deflection and slope influence matrices of piecewise-constant pressure elements.

    Parameters
    ----------
    nodes : (M,) array
        Collocation points X_i (the element midpoints, M = N, or any other points).
    boundaries : (N+1,) array
        Element boundaries e_0 < ... < e_N.
    material : Material
    V : float
        Dimensionless speed v tau/beta.
    speed_derivative : bool
        Also return dG/d ln V and dD/d ln V (from the same qt values: the module docstring).

    Returns
    -------
    G : (M, N) array
        G_ij = Kint(X_i - e_j) - Kint(X_i - e_(j+1)), so U = (2 lam/pi) G P.
    D : (M, N) array
        D_ij = K~(X_i - e_j) - K~(X_i - e_(j+1)) = dG_ij/dX_i, so dU/dX = (2 lam/pi) D P.
    dG, dD : (M, N) arrays
        With ``speed_derivative``: their derivatives in ln V.
    """
    shape = (nodes.size, boundaries.size - 1)
    out = tuple(np.empty(shape) for _ in range(4 if speed_derivative else 2))
    rows = max(1, _BLOCK_ENTRIES // boundaries.size)
    blocks = [slice(start, start + rows) for start in range(0, nodes.size, rows)]
    lengths = _whole_matrix_lengths(nodes, boundaries, material.terms(V), blocks) if len(blocks) > 1 else None
    for block in blocks:
        columns = _kernels(nodes[block, None] - boundaries[None, :], material, V, speed_derivative, lengths)
        for matrix, c in zip(out, columns):
            np.subtract(c[:, 1:], c[:, :-1], out=matrix[block])
    return out


def _whole_matrix_lengths(nodes, boundaries, terms, blocks):
    """The lengths of each retarded term's series (:func:`series_lengths`) that the whole matrix of r = X_i - e_j
    needs, found block by block: every block then evaluates qt with them, and the matrices are those of one
    evaluation of the whole matrix, to the last bit (a block's own range of |z| could take fewer terms)."""
    extremes = [[0.0, math.inf] for _ in terms]
    for block in blocks:
        r = nodes[block, None] - boundaries[None, :]
        for extreme, (_, Vm) in zip(extremes, terms):
            if Vm == 0 or math.isinf(Vm):
                continue
            small, large = series_extremes(np.abs(r / Vm))
            extreme[0], extreme[1] = max(extreme[0], small), min(extreme[1], large)
    return [series_lengths(*extreme) for extreme in extremes]


def uniform_influence_matrices(n, half_width, material, V):
    """Toeplitz influence matrices (G, D) on a uniform mesh of n elements of width 2B.

    Only the 2n distinct element-edge offsets are evaluated; the matrices are
    then expanded with :func:`scipy.linalg.toeplitz`.
    """
    offsets = 2.0 * half_width * np.arange(-(n - 1), n)   # X_i - X_j
    minus_kint, minus_k = _kernels(np.concatenate([offsets - half_width, [offsets[-1] + half_width]]),
                                   material, V)
    g, d = minus_kint[:-1] - minus_kint[1:], minus_k[:-1] - minus_k[1:]   # r = off + B, then off - B
    return (linalg.toeplitz(g[n - 1:], g[n - 1::-1]), linalg.toeplitz(d[n - 1:], d[n - 1::-1]))
