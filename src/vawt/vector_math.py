"""exp, atan2 and sin/cos that numba can vectorize: element functions made of arithmetic only.

The rotor step evaluates ``exp`` (the exponential lags of the TUDk filter and of the dynamic-stall
models), ``atan2`` (the angle of attack) and ``sin``/``cos`` (Beddoes-Leishman's normal and
chordwise coefficients) once or more per element and step. numba compiles
``math.exp`` and ``math.atan2`` to calls of the C library; a loop that contains a call is not
vectorized, so these calls cost several nanoseconds each and keep the loops around them scalar.
numba vectorizes them only through Intel's SVML, which needs an llvmlite built with the SVML patch;
the llvmlite wheels of the Python package index are not (``numba -s`` prints "llvmlite Using SVML
Patched LLVM: False"), so no library gives a vectorizable form here. The functions below are
the classical Cephes algorithms, written with arithmetic, comparisons, ``copysign`` and bit casts
only, so that LLVM's loop vectorizer can turn a loop that calls them into SIMD code. With
``inline="always"`` they cost nothing to call.

Accuracy (tested in ``tests/core/test_vector_math.py`` against the C library over the whole
double range): :func:`exp_element` within 2 units in the last place (ulp) for every finite
argument, with the C library's results at 0, the overflow and underflow limits, +-inf and NaN;
:func:`atan2_element` within 2 ulp of the result (measured at most 1 ulp) for finite arguments, with
the C library's signs of zero and its quadrants; NaN in, NaN out. With both arguments infinite
:func:`atan2_element` returns NaN, not the C library's odd multiple of pi/4 (the rotor's velocities
are finite; an infinite one is an error upstream).

References
----------
S. L. Moshier, Cephes Mathematical Library 2.8 (2000), ``exp.c`` and ``atan.c``: the range
reductions, the rational approximations and their coefficients (public domain).
J.-M. Muller, Elementary Functions: Algorithms and Implementation, 3rd ed., Birkhauser (2016),
ch. 11 (Cody-Waite reduction) and 2.2 (the "magic number" rounding to an integer).
W. J. Cody and W. Waite, Software Manual for the Elementary Functions, Prentice-Hall (1980).
"""

import math

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

from vawt import numba_cache  # noqa: F401 (first: the package-wide cache stamp)

__all__ = ["atan2_element", "exp_decay", "exp_element", "sincos_element"]


@intrinsic
def _float_from_bits(typingctx, bits):
    """The float64 whose IEEE 754 bit pattern is the int64 ``bits`` (a bit cast, no conversion)."""
    sig = types.float64(types.int64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return sig, codegen


@intrinsic
def _bits_from_float(typingctx, value):
    """The int64 holding the IEEE 754 bit pattern of the float64 ``value``."""
    sig = types.int64(types.float64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return sig, codegen


# exp (Cephes exp.c): x = n ln 2 + r, |r| <= ln(2)/2, exp(r) = 1 + 2 r P(r^2) / (Q(r^2) - r P(r^2)).
_LOG2E = 1.4426950408889634073599
_LN2_HI = 6.93145751953125e-1  # ln 2 split in two: n * _LN2_HI is exact for |n| < 2^11
_LN2_LO = 1.42860682030941723212e-6
_EXP_P0 = 1.26177193074810590878e-4
_EXP_P1 = 3.02994407707441961300e-2
_EXP_P2 = 9.99999999999999999910e-1
_EXP_Q0 = 3.00198505138664455042e-6
_EXP_Q1 = 2.52448340349684104192e-3
_EXP_Q2 = 2.27265548208155028766e-1
_EXP_Q3 = 2.00000000000000000009e0
# 1.5 * 2^52: adding it rounds a float of magnitude < 2^51 to an integer held in the low bits.
_ROUNDING_MAGIC = 6755399441055744.0
_EXP_OVERFLOW = 709.782712893384  # ln(DBL_MAX): above, exp is +inf
_EXP_UNDERFLOW = -745.1332191019412  # ln of half the smallest subnormal: below, exp is 0


@njit(cache=True, error_model="numpy", inline="always")
def _exp_reduced(xc):
    """e^r [-] and n of e^xc = e^r 2^n, for a clamped finite ``xc`` [-] (Cephes ``exp``):
    n = round(xc / ln 2) by the magic-number addition, r = xc - n ln 2 in two parts
    (Cody-Waite), and the Pade form of e^r."""
    shifted = xc * _LOG2E + _ROUNDING_MAGIC
    n_float = shifted - _ROUNDING_MAGIC
    n = _bits_from_float(shifted) - _bits_from_float(_ROUNDING_MAGIC)
    r = (xc - n_float * _LN2_HI) - n_float * _LN2_LO
    rr = r * r
    p = r * ((_EXP_P0 * rr + _EXP_P1) * rr + _EXP_P2)
    q = ((_EXP_Q0 * rr + _EXP_Q1) * rr + _EXP_Q2) * rr + _EXP_Q3
    return 1.0 + 2.0 * (p / (q - p)), n


@njit(cache=True, error_model="numpy", inline="always")
def exp_element(x):
    """e^x [-] of a float64 ``x`` [-], within 2 ulp, with arithmetic only (vectorizable).

    Cephes ``exp`` (:func:`_exp_reduced`), and the scale 2^n built from its bit pattern in two
    factors, so that results down to the smallest subnormal come out as the C library's do.
    """
    xc = -746.0 if x < -746.0 else (710.0 if x > 710.0 else x)  # NaN passes, handled below
    e_r, n = _exp_reduced(xc)
    n1 = n >> 1  # 2^n = 2^n1 2^n2, each factor a normal number for n in [-1077, 1025]
    n2 = n - n1
    value = e_r * _float_from_bits((n1 + 1023) << 52) * _float_from_bits((n2 + 1023) << 52)
    value = 0.0 if x < _EXP_UNDERFLOW else value
    value = float("inf") if x > _EXP_OVERFLOW else value
    return x if x != x else value


#: Below this argument e^x is not a normal number (ln of the smallest normal double, 2^-1022).
_EXP_NORMAL_MIN = -708.3964185322641
#: Above this argument :func:`exp_decay` gives +inf (2^n in one factor needs n <= 1023).
_EXP_DECAY_MAX = 709.0


@njit(cache=True, error_model="numpy", inline="always")
def exp_decay(x):
    """e^x [-] of a decay exponent ``x`` [-]: :func:`exp_element` bit for bit for
    -708.396 <= x <= 709, 0 below, +inf above; NaN stays NaN.

    The same reduction (:func:`_exp_reduced`) with the scale 2^n in one factor instead of two:
    exact, and the same result, for a normal e^x, where the second factor (for subnormal
    results) is not needed. Below the normal range it gives 0 where exp_element gives a
    subnormal number (less than 2.3e-308, a decay factor indistinguishable from 0); above 709
    +inf (exp_element: finite up to 709.78). Vectorizable like exp_element with about a quarter
    fewer operations (the ten decay factors of :func:`vawt.beddoes_leishman.bl_arrays` took 21
    of its 70 us with exp_element, measured).
    """
    xc = x if x > _EXP_NORMAL_MIN else _EXP_NORMAL_MIN
    xc = xc if xc < _EXP_DECAY_MAX else _EXP_DECAY_MAX
    e_r, n = _exp_reduced(xc)
    value = e_r * _float_from_bits((n + 1023) << 52)
    value = 0.0 if x < _EXP_NORMAL_MIN else value
    value = float("inf") if x > _EXP_DECAY_MAX else value
    return x if x != x else value


# atan (Cephes atan.c) on [0, 1]: t <= 0.66 direct, else pi/4 + atan((t - 1)/(t + 1)), with
# atan(u) = u + u z P(z) / Q(z), z = u^2, |u| <= 0.66.
_ATAN_P0 = -8.750608600031904122785e-1
_ATAN_P1 = -1.615753718733365076637e1
_ATAN_P2 = -7.500855792314704667340e1
_ATAN_P3 = -1.228866684490136173410e2
_ATAN_P4 = -6.485021904942025371773e1
_ATAN_Q0 = 2.485846490142306297962e1  # Q has a leading coefficient 1
_ATAN_Q1 = 1.650270098316988542046e2
_ATAN_Q2 = 4.328810604912902668951e2
_ATAN_Q3 = 4.853903996359136964868e2
_ATAN_Q4 = 1.945506571482613964425e2
_PI_4 = 7.85398163397448309616e-1
_PI_2 = 1.57079632679489661923e0
_PI = 3.14159265358979323846e0
_PI_2_LO = 6.123233995736765886130e-17  # pi/2 - _PI_2 (Cephes MOREBITS)


@njit(cache=True, error_model="numpy", inline="always")
def atan2_element(y, x):
    """The angle [rad] in [-pi, pi] of the vector (x, y), as ``math.atan2(y, x)``, vectorizable.

    The ratio t = min(|x|, |y|) / max(|x|, |y|) in [0, 1] takes the Cephes arctangent; the octant
    follows from which component is larger and from the signs of x and y (``copysign``, so that
    signed zeros give the C library's +-0 and +-pi). Both arguments infinite give NaN.
    """
    ax = abs(x)
    ay = abs(y)
    big = ay if ay > ax else ax
    small = ax if ay > ax else ay
    t = small / big if big > 0.0 else 0.0 * (big + small)  # 0 at the origin; NaN stays NaN
    upper = t > 0.66
    u = (t - 1.0) / (t + 1.0) if upper else t
    z = u * u
    p = (((_ATAN_P0 * z + _ATAN_P1) * z + _ATAN_P2) * z + _ATAN_P3) * z + _ATAN_P4
    q = ((((z + _ATAN_Q0) * z + _ATAN_Q1) * z + _ATAN_Q2) * z + _ATAN_Q3) * z + _ATAN_Q4
    a = u + u * (z * p / q)
    a = (_PI_4 + (a + 0.5 * _PI_2_LO)) if upper else a
    negative_x = math.copysign(1.0, x) < 0.0  # x < 0 or x = -0
    # the octant, each case with one rounding: atan(1/t) = pi/2 - atan(t), and pi - angle for x < 0
    if ay > ax:
        a = (_PI_2 + (a + _PI_2_LO)) if negative_x else (_PI_2 - (a - _PI_2_LO))
    else:
        a = (_PI - (a - 2.0 * _PI_2_LO)) if negative_x else a
    return math.copysign(a, y)  # LLVM's copysign intrinsic: vectorizable


# sin and cos (Cephes sin.c): x = j pi/4 + z, |z| <= pi/4, j even, pi/4 in three parts (Cody-Waite;
# each product with j exact for j < 2^29); sin z = z + z^3 S(z^2), cos z = 1 - z^2/2 + z^4 C(z^2).
_FOUR_OVER_PI = 1.27323954473516268615
_DP1 = 7.85398125648498535156e-1
_DP2 = 3.77489470793079817668e-8
_DP3 = 2.69515142907905952645e-15
_SIN_S0 = 1.58962301576546568060e-10
_SIN_S1 = -2.50507477628578072866e-8
_SIN_S2 = 2.75573136213857245213e-6
_SIN_S3 = -1.98412698295895385996e-4
_SIN_S4 = 8.33333333332211858878e-3
_SIN_S5 = -1.66666666666666307295e-1
_COS_C0 = -1.13585365213876817300e-11
_COS_C1 = 2.08757008419747316778e-9
_COS_C2 = -2.75573141792967388112e-7
_COS_C3 = 2.48015872888517045348e-5
_COS_C4 = -1.38888888888730564116e-3
_COS_C5 = 4.16666666666665929218e-2


@njit(cache=True, error_model="numpy", inline="always")
def sincos_element(x):
    """(sin x, cos x) [-] of an angle ``x`` [rad], with arithmetic only (vectorizable).

    Cephes ``sin`` and ``cos`` with one range reduction for both: the octant j (made even) from
    ``floor``, the reduced angle z in three parts of pi/4, and the two polynomials, swapped and
    signed by j and the sign of x. Accurate for |x| < 2^29 (about 5e8 rad; beyond, the
    reduction loses digits, where Cephes returns 0 with an error); +-inf and NaN give NaN.
    """
    ax = abs(x)
    y = np.floor(ax * _FOUR_OVER_PI)  # np.floor stays a float (math.floor is an int in numba)
    j = y - 8.0 * np.floor(y * 0.125)  # y mod 8, exact
    odd = j - 2.0 * np.floor(j * 0.5) != 0.0
    y = y + 1.0 if odd else y
    j = j + 1.0 if odd else j
    j = j - 8.0 if j >= 8.0 else j  # 0, 2, 4 or 6
    z = ((ax - y * _DP1) - y * _DP2) - y * _DP3
    zz = z * z
    s = z + z * (zz * (((((_SIN_S0 * zz + _SIN_S1) * zz + _SIN_S2) * zz + _SIN_S3) * zz
                         + _SIN_S4) * zz + _SIN_S5))
    c = 1.0 - 0.5 * zz + zz * zz * (((((_COS_C0 * zz + _COS_C1) * zz + _COS_C2) * zz + _COS_C3)
                                     * zz + _COS_C4) * zz + _COS_C5)
    swap = (j == 2.0) | (j == 6.0)  # sin x = +-cos z, cos x = +-sin z
    sin_x = c if swap else s
    cos_x = s if swap else c
    # sin(-x) = -sin x, with the sign of x = -0
    sin_x = -sin_x if (j >= 4.0) != (math.copysign(1.0, x) < 0.0) else sin_x
    cos_x = -cos_x if (j == 2.0) | (j == 4.0) else cos_x
    return sin_x, cos_x
