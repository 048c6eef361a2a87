"""Vectorizable exp and log for the membership hot loop.

numba's ``**`` calls libm's scalar ``pow`` (about 27 ns here), which keeps
LLVM from vectorizing the loop; without SVML (the pip llvmlite wheels have
none) there is no vector pow.  These polynomial versions compile to straight
vector code.  ``pow_pos(y, b) = exp(b log y)`` agrees with libm's pow to a
few ULP (relative error below 1e-14 over the range the controller uses; a
tested property), so memberships agree with NumPy to ~1e-15.
"""

from __future__ import annotations

from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic


@intrinsic
def _f64_bits(typingctx, x):
    sig = types.int64(types.float64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return sig, codegen


@intrinsic
def _bits_f64(typingctx, i):
    sig = types.float64(types.int64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return sig, codegen


_LN2_HI = 6.93147180369123816490e-01  # fdlibm's split of ln 2
_LN2_LO = 1.90821492927058770002e-10
_INV_LN2 = 1.44269504088896338700e00
_SQRT2 = 1.4142135623730951
_TINY = 1e-300  # log's argument floor: keeps it a normal number
_EXP_LIMIT = 700.0  # exp's argument clamp: keeps 2**k a normal number
_TWO52 = 4503599627370496.0
_INF = float("inf")
_ROUND_MAGIC = 6755399441055744.0  # 1.5 * 2**52
_ROUND_MAGIC_BITS = 0x4338000000000000


@njit(cache=True, inline="always", error_model="numpy")
def log_pos(y):
    """Natural log of y > 0 (y below 1e-300 is taken as 1e-300)."""
    y = max(y, _TINY)
    bits = _f64_bits(y)
    # The exponent as a float without an int-to-float conversion (AVX2 has no
    # vector one for 64-bit integers): put it in the mantissa of 2**52.
    ef = _bits_f64(((bits >> 52) & 0x7FF) | 0x4330000000000000) - (_TWO52 + 1023.0)
    m = _bits_f64((bits & 0x000FFFFFFFFFFFFF) | 0x3FF0000000000000)  # in [1, 2)
    big = m > _SQRT2
    m = m * 0.5 if big else m
    ef = ef + 1.0 if big else ef
    s = (m - 1.0) / (m + 1.0)  # |s| <= 0.1716
    s2 = s * s
    # sum_{k=0..10} s2**k / (2k + 3), by Estrin's scheme (short dependency chains)
    s4 = s2 * s2
    s8 = s4 * s4
    q0 = 1.0 / 3.0 + s2 * (1.0 / 5.0)
    q1 = 1.0 / 7.0 + s2 * (1.0 / 9.0)
    q2 = 1.0 / 11.0 + s2 * (1.0 / 13.0)
    q3 = 1.0 / 15.0 + s2 * (1.0 / 17.0)
    q4 = 1.0 / 19.0 + s2 * (1.0 / 21.0)
    q5 = 1.0 / 23.0
    p = (q0 + s4 * q1) + s8 * ((q2 + s4 * q3) + s8 * (q4 + s4 * q5))
    log_m = 2.0 * s + 2.0 * s * s2 * p
    return ef * _LN2_HI + (log_m + ef * _LN2_LO)


@njit(cache=True, inline="always", error_model="numpy")
def exp_clamped(x):
    """exp(x); inf above 709 and 0 below -708, like libm's over- and underflow.

    Between +-700 and +-709 the result saturates at exp(+-700), which keeps
    2**k a normal number; in 1 / (1 + exp(.)) that is invisible (< 1e-304).
    """
    x_in = x
    x = min(max(x, -_EXP_LIMIT), _EXP_LIMIT)
    # Round x / ln 2 to the integer k by the 1.5 * 2**52 trick, which also
    # leaves k in the low bits (AVX2 has no vector float-to-int64 conversion).
    t = x * _INV_LN2 + _ROUND_MAGIC
    k_bits = _f64_bits(t) - _ROUND_MAGIC_BITS
    k = t - _ROUND_MAGIC
    r = (x - k * _LN2_HI) - k * _LN2_LO  # |r| <= 0.347
    # Taylor series to r**13 by Estrin's scheme (short dependency chains)
    r2 = r * r
    r4 = r2 * r2
    r8 = r4 * r4
    q0 = 1.0 + r
    q1 = 1.0 / 2.0 + r * (1.0 / 6.0)
    q2 = 1.0 / 24.0 + r * (1.0 / 120.0)
    q3 = 1.0 / 720.0 + r * (1.0 / 5040.0)
    q4 = 1.0 / 40320.0 + r * (1.0 / 362880.0)
    q5 = 1.0 / 3628800.0 + r * (1.0 / 39916800.0)
    q6 = 1.0 / 479001600.0 + r * (1.0 / 6227020800.0)
    p = ((q0 + r2 * q1) + r4 * (q2 + r2 * q3)) + r8 * ((q4 + r2 * q5) + r4 * q6)
    y = p * _bits_f64((k_bits + 1023) << 52)
    y = _INF if x_in > 709.0 else y
    return 0.0 if x_in < -708.0 else y


@njit(cache=True, inline="always", error_model="numpy")
def pow_pos(y, b):
    """y ** b for y >= 0 and b >= 0.5 (the fast path's domain), vectorizable."""
    return exp_clamped(b * log_pos(y))
