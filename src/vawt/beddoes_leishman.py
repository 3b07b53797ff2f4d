"""Beddoes-Leishman dynamic stall, the González variant of OpenFAST AeroDyn (UAMod 2).

The model follows the indicial (Kelvin-chain) formulation of Leishman & Beddoes (1989) as
implemented in OpenFAST's UnsteadyAero module with ``UAMod = 2`` (B-L González) and
``FLookup = True`` (the separation points f', f'_c, f'_m looked up from the static polar), as
documented by Damiani & Hayman (2019). Each blade element carries the discrete states of the
chain; one step maps the states at t and the inputs at t + dt (angle of attack, relative speed)
to the states and the coefficients (C_L, C_D, C_M) at t + dt, the order in which the UA driver
calls ``UA_CalcOutput`` and ``UA_UpdateStates``. Equation numbers ``(UA n)`` are those of the
theory manual as cited in the OpenFAST source. The per-row constants (from the airfoil file,
defaults, or the polar) are in :mod:`vawt.beddoes_leishman_constants`.

Where this implementation deviates from OpenFAST (each marked ``deviation`` in the code):

1. Vortex lift on both sides: OpenFAST holds C_n^v >= 0, so that there is no vortex lift in
   negative stall; a VAWT blade stalls on both sides every revolution, so C_n^v is held to the
   sign of the vortex feed C_V (the sign of alpha_e) instead. Identical for alpha_e > 0.
2. Reverse flow and deep stall: OpenFAST keeps integrating the chain through any angle of
   attack and blends the outputs to the static polar between UACutout - 5 deg and UACutout.
   Here the outputs are blended the same way, and where the blend weight is zero
   (|alpha| >= UACutout, e.g. reverse flow through +-180 deg) the chain is restarted as at the
   first step, so that the wrap of alpha at +-180 deg and the deep-stall excursion leave no
   memory; the chain resumes from the quasi-steady state when the angle comes back.
3. The separation point f' from the lift of the Gonzalez form, ((3 sqrt(r) - 1)/2)^2 with
   r = C_n / (C_nalpha (alpha - alpha_0)), is taken with r held to [1/9, 1] (f' in [0, 1],
   monotonic in r; OpenFAST lets f' rise again to 0.25 for r < 1/9), and f' = 1 at
   alpha = alpha_0 (OpenFAST: 0.25 there). f'' and f''_c are held >= 0 under the square roots.
4. At a step of zero length the state is returned unchanged with the coefficients of the last
   step (OpenFAST never takes one).

References
----------
J. G. Leishman and T. S. Beddoes, A semi-empirical model for dynamic stall, J. American
Helicopter Society 34(3) (1989) 3-17.
R. Damiani and G. Hayman, The Unsteady Aerodynamics Module for FAST 8, NREL/TP-5000-66347
(2019).
OpenFAST, modules/aerodyn/src/UnsteadyAero.f90 (ComputeKelvinChain, UA_UpdateDiscOtherState,
UA_CalcOutput, UA_BlendSteady) and AirfoilInfo.f90 (CalculateUACoeffs), Apache-2.0 (read, not
copied).
"""

import math

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic
from numba.np.arrayobj import make_array, populate_array

from vawt import numba_cache  # noqa: F401 (first: the package-wide cache stamp)
from vawt.beddoes_leishman_constants import (  # noqa: F401 (re-exported)
    _A1,
    _A2,
    _A5,
    _A5B5,
    _AB,
    _ALPHA0,
    _B1,
    _B2,
    _B5,
    _CD0,
    _CHORD,
    _CM0,
    _CN1,
    _CN2,
    _CNA,
    _CUT,
    _CUTD,
    _FILT,
    _INV_C,
    _INV_CNA,
    _INV_SOUND,
    _INV_STSH,
    _INV_TF0,
    _INV_TP,
    _INV_TV0,
    _INV_TVL,
    _SOUND,
    _TF0,
    _TVL,
    _XCP,
    DEFAULTS,
    PARAMETER_NAMES,
    SPEED_OF_SOUND,
    BeddoesLeishmanParameters,
    beddoes_leishman_parameters,
    derived_parameters,
)
from vawt.polars import ALPHA_STEP
from vawt.vector_math import exp_decay, sincos_element

#: Largest Mach number used in the chain: the theory is compressible but OpenFAST warns above
#: 0.3 (UA_CheckMachNumber); faster blade elements use M = 0.3.
MACH_LIMIT = 0.3
#: Smallest relative speed [m/s] in the chain (OpenFAST UA_u_min); below 1 m/s the outputs blend
#: to the static polar (UA_BlendSteady).
MIN_SPEED = 0.01
#: The González offset of the chord-force separation point (OpenFAST Gonzalez_factor, UA 1.40).
GONZALEZ_FACTOR = 0.2

#: Names of the per-element memory channels (:attr:`vawt.rotor.RotorState.stall_memory`), in the
#: order of the memory's first axis: the memory is stored by channel, (MEMORY_SIZE, N_r, N_c), so
#: that the chain reads and writes each channel at unit stride (:func:`bl_arrays`).
MEMORY_NAMES = (
    "alpha_filt", "q", "q_f", "Kalpha_f", "Kq_f", "X1", "X2", "X3", "X4", "Kprime_alpha",
    "Kprime_q", "K3prime_q", "Kprimeprime_q", "Dp", "Cn_pot", "Cn_prime", "Df", "Df_c", "Df_m",
    "fprime", "fprime_c", "fprime_m", "tau_V", "Cn_v", "C_V", "sigma1", "cl", "cd", "cm",
)
(_M_AF, _M_Q, _M_QF, _M_KAF, _M_KQF, _M_X1, _M_X2, _M_X3, _M_X4, _M_KPA, _M_KPQ, _M_K3Q, _M_K2Q,
 _M_DP, _M_CNPOT, _M_CNP, _M_DF, _M_DFC, _M_DFM, _M_FP, _M_FPC, _M_FPM, _M_TAUV, _M_CNV, _M_CV,
 _M_SIG, _M_CL, _M_CD, _M_CM) = range(len(MEMORY_NAMES))
MEMORY_SIZE = len(MEMORY_NAMES)
_TWO_THIRDS, _ONE_THIRD, _SEVEN_TWELFTHS = 2.0 / 3.0, 1.0 / 3.0, 7.0 / 12.0


# --------------------------------------------------------------------------- the chain

@njit(cache=True, inline="always")
def _grid_point(alpha, n):
    """Index and weight of alpha (wrapped to [-pi, pi]) on a row's table of n angles, linear.

    The caller reads the table (a table passed to a helper costs two atomic reference counts
    per element).
    """
    a = alpha
    if a > math.pi:
        a -= 2.0 * math.pi
    elif a < -math.pi:
        a += 2.0 * math.pi
    fa = (a + math.pi) * (1.0 / ALPHA_STEP)
    ia = int(min(fa, n - 2.0)) if fa > 0.0 else 0
    return ia, fa - ia


@njit(cache=True, error_model="numpy", inline="always")
def _near(alpha, ref):
    """alpha shifted by a multiple of 2 pi to lie within pi of ref (OpenFAST AddOrSub2Pi).

    The number of turns k >= 1 from ceil, without a loop (which would keep the chain's loop
    scalar): alpha - ref in (pi, 3 pi] gives k = 1, alpha - 2 pi, as one pass of OpenFAST's
    loop; for more turns the result differs from repeated steps of 2 pi by rounding only.
    """
    d = alpha - ref
    turns_down = max(np.ceil((d - math.pi) * (0.5 / math.pi)), 1.0)
    turns_up = max(np.ceil((-math.pi - d) * (0.5 / math.pi)), 1.0)
    turns = turns_down if d > math.pi else (-turns_up if d < -math.pi else 0.0)
    return alpha - turns * (2.0 * math.pi) if turns != 0.0 else alpha


@njit(cache=True, inline="always")
def _blend_cosine(x, lo, hi):
    """0 below lo, 1 above hi, a half cosine between (OpenFAST BlendCosine)."""
    if x <= lo:
        return 0.0
    if x >= hi:
        return 1.0
    return 0.5 * (1.0 - math.cos(math.pi * (x - lo) / (hi - lo)))


@njit(cache=True, inline="always")
def _separation_points(cl, cd, cm, alpha_f, alpha0, cna, cd0, cm0):
    """f', f'_c, f'_m at the lagged angle alpha_f from the static (C_L, C_D, C_M) there
    (UA 1.32-1.33)."""
    a = _near(alpha_f, alpha0)
    d = a - alpha0
    sa, ca = sincos_element(alpha_f)  # a differs from alpha_f by k 2 pi
    cn = cl * ca + (cd - cd0) * sa
    cc = cl * sa - (cd - cd0) * ca
    fc_limit = (1.0 + GONZALEZ_FACTOR) ** 2
    if abs(d) < 1e-9:
        f = 1.0  # deviation 3: the attached limit at alpha0
        fc = fc_limit
    else:
        inv = 1.0 / (cna * d)
        r = min(max(cn * inv, 1.0 / 9.0), 1.0)  # deviation 3: r in [1/9, 1]
        f = (1.5 * math.sqrt(r) - 0.5) ** 2  # (UA 1.32a), Gonzalez form ((3 sqrt(r) - 1) / 2)^2
        # (UA 1.32b), Gonzalez form with alpha in place of tan(alpha)
        fc = fc_limit if a == 0.0 else min(fc_limit, (cc * inv / a + GONZALEZ_FACTOR) ** 2)
    fm = 0.0 if abs(cn) < 0.01 else (cm - cm0) / cn  # González's f'_m
    return f, fc, fm


@njit(cache=True, inline="always")
def _lag(y, e_full, e_half, x, x_prev):
    """Deficiency function Y_n = Y_{n-1} exp(-h) + (x_n - x_{n-1}) exp(-h/2) (Get_ExpEqn)."""
    return y * e_full + (x - x_prev) * e_half


#: Blade elements per block of the chain's loop in :func:`bl_arrays`: the loop writes its results
#: into a scratch array of this many columns on the stack, which plain loops then copy into the
#: output arrays.
_BLOCK = 64
#: Rows of that scratch array: the memory channels (:data:`MEMORY_NAMES`), then the separation,
#: C_L, C_D, C_M before the blend to the static polar, and 1 where the blend weight lies strictly
#: between 0 and 1 (else 0).
_N_SCRATCH = MEMORY_SIZE + 5
_S_SEP, _S_CL, _S_CD, _S_CM, _S_BAND = range(MEMORY_SIZE, _N_SCRATCH)
#: Rows of the scratch array of the input-only terms (the order of :data:`_T_U` ...).
(_T_U, _T_INV_U, _T_INV_M, _T_BETA, _T_INV_BETA, _T_DS, _T_TA, _T_TQ, _T_KMQ2, _T_LP, _T_EA,
 _T_EQ, _T_E1, _T_E2, _T_E5, _T_EMQ, _T_EP, _T_EF0, _T_EV, _T_SIN, _T_COS) = range(21)
_N_TERMS = 21
_SCRATCH_TYPE = types.Array(types.float64, 2, "C")


def _stack_array(n_rows):
    """An intrinsic that gives a float64 array (n_rows, _BLOCK), C order, on the stack.

    Why on the stack: LLVM vectorizes a loop only if it can tell that the loop's stores do not
    overwrite what the loop reads, and for arrays that the caller passes (or that NumPy
    allocates) it must test every pair of a written and another accessed array at run time; a
    loop of 30 written channels and some 40 read ones needs hundreds of such tests, more than
    LLVM makes (eight), and stays scalar. A stack array that never leaves the function cannot
    share memory with any other array, and its rows lie a compile-time distance apart, so the
    loop that writes only there needs no test (numba has no stack arrays of its own). The array
    has no owner (a null meminfo): it must not outlive the call, so it is never returned or
    stored.
    """
    @intrinsic
    def stack_array(typingctx):
        def codegen(context, builder, signature, args):
            intp = context.get_value_type(types.intp)
            data = cgutils.alloca_once(builder, ir.DoubleType(), size=n_rows * _BLOCK)
            array = make_array(_SCRATCH_TYPE)(context, builder)
            populate_array(
                array, data=data,
                shape=[ir.Constant(intp, n_rows), ir.Constant(intp, _BLOCK)],
                strides=[ir.Constant(intp, 8 * _BLOCK), ir.Constant(intp, 8)],
                itemsize=ir.Constant(intp, 8), meminfo=None,
            )
            return array._getvalue()

        return _SCRATCH_TYPE(), codegen

    return stack_array


_stack_scratch = _stack_array(_N_SCRATCH)
_stack_terms = _stack_array(_N_TERMS)


@njit(cache=True, error_model="numpy")
def bl_arrays(values, tables, sep_in, flag, memory, alpha_in, speed_in, cl_q_in, cd_q_in, cm_q_in,
              dt):
    """Advance every blade element over dt; new arrays, the inputs untouched.

    Per row, in blocks of up to :data:`_BLOCK` elements, two loops that LLVM vectorizes (four
    elements at a time): the terms of the inputs alone (speed terms, ten exponential decay
    factors by :func:`exp_decay`, sin/cos alpha), then the chain (attached flow; separated flow
    and vortex lift; outputs; other states). Both are written without branches that LLVM cannot
    turn into selects (no loop, no call of the C library, every memory channel read whether the
    element restarts or not), read each channel of the memory at t at unit stride (the memory
    is stored by channel) with an unsigned element index (a signed one is tested for a negative
    value per element, which turns the loads into gathers of single elements), and write only
    to scratch arrays on the stack (:func:`_stack_array`); plain loops then blend the elements
    inside the blend bands (scalar, with the C library's cosine) and copy the block into the
    output arrays. In one loop the terms and the chain took the same time (measured).

    Parameters
    ----------
    values : numpy.ndarray
        The rows' constants (:data:`PARAMETER_NAMES`), (N_r, n_values).
    tables : numpy.ndarray
        The rows' static polars on the grid, (N_r, n_alpha, 3).
    sep_in, flag, memory : numpy.ndarray
        As ``s``, ``flag`` and ``memory`` of :func:`beddoes_leishman_update`, at t; ``memory``
        (MEMORY_SIZE, N_r, N_c).
    alpha_in : numpy.ndarray
        Angle of attack at t + dt [rad], in [-pi, pi], (N_r, N_c).
    speed_in : numpy.ndarray
        Relative speed |V| at t + dt [m/s].
    cl_q_in, cd_q_in, cm_q_in : numpy.ndarray
        Static coefficients at alpha (for the blend to the static polar).
    dt : float
        Step [s]; at dt <= 0 the state is returned unchanged (deviation 4).

    Returns
    -------
    tuple
        (separation, flag, memory, C_L, C_D, C_M) at t + dt; separation = sign(alpha_e)
        (1 - f'') [-]. An element starts from rest (no memory yet: the first step, or after
        a restart) where its flag is 0 or |alpha| >= UACutout.

    Raises
    ------
    ValueError
        A memory of another shape than (MEMORY_SIZE, N_r, N_c), e.g. one stored element by
        element (N_r, N_c, MEMORY_SIZE), the layout before the memory was stored by channel.
    """
    rows, nc = alpha_in.shape
    if memory.shape != (MEMORY_SIZE, rows, nc):
        raise ValueError("beddoes_leishman: the memory must have the shape (MEMORY_SIZE, N_r, "
                         "N_c), one block per channel (vawt.beddoes_leishman.MEMORY_NAMES)")
    sep_new = np.empty((rows, nc))
    flag_new = np.empty((rows, nc), dtype=np.int8)
    mem_new = np.empty_like(memory)
    cl_out, cd_out, cm_out = np.empty((rows, nc)), np.empty((rows, nc)), np.empty((rows, nc))
    if dt <= 0.0:  # deviation 4: no time passes
        for k in range(MEMORY_SIZE):
            for i in range(rows):
                for b in range(nc):
                    mem_new[k, i, b] = memory[k, i, b]
        for i in range(rows):
            for b in range(nc):
                sep_new[i, b], flag_new[i, b] = sep_in[i, b], flag[i, b]
                if flag[i, b] == 0:
                    cl_out[i, b], cd_out[i, b], cm_out[i, b] = (
                        cl_q_in[i, b], cd_q_in[i, b], cm_q_in[i, b]
                    )
                else:
                    cl_out[i, b], cd_out[i, b], cm_out[i, b] = (
                        memory[_M_CL, i, b], memory[_M_CD, i, b], memory[_M_CM, i, b]
                    )
        return sep_new, flag_new, mem_new, cl_out, cd_out, cm_out
    inv_dt = 1.0 / dt
    n_alpha = tables.shape[1]
    mem = memory  # (a short name in the element's code)
    out = _stack_scratch()
    tt = _stack_terms()
    for i in range(rows):
        p = values[i]
        table = tables[i]
        # the row's constants (read once: LLVM does not hoist loads past the loop's stores)
        alpha0, cna0, c, inv_c, inv_cna = p[_ALPHA0], p[_CNA], p[_CHORD], p[_INV_C], p[_INV_CNA]
        a1, a2, a5, cd0, cm0 = p[_A1], p[_A2], p[_A5], p[_CD0], p[_CM0]
        cn1, cn2, cut, cut_lo = p[_CN1], p[_CN2], p[_CUT], p[_CUT] - p[_CUTD]
        t_vl, inv_tvl, inv_stsh, xcp = p[_TVL], p[_INV_TVL], p[_INV_STSH], p[_XCP]
        inv_sound = p[_INV_SOUND]
        inv_t_i = p[_SOUND] * inv_c
        t_i = c * inv_sound  # (UA 1.11c)
        ab, a5b5, filt = p[_AB], p[_A5B5], p[_FILT]
        b1, b2, b5 = p[_B1], p[_B2], p[_B5]
        inv_tp, inv_tf0, inv_tv0 = p[_INV_TP], p[_INV_TF0], p[_INV_TV0]
        for b0 in range(0, nc, _BLOCK):
            n = min(_BLOCK, nc - b0)
            for lane in range(n):  # the terms of the inputs alone (vectorized)
                b = np.uint64(b0 + lane)  # unsigned: no test of a negative index
                # speed, Mach number and time constants
                u = max(speed_in[i, b], MIN_SPEED)
                mach = min(u * inv_sound, MACH_LIMIT)
                beta2 = 1.0 - mach * mach
                beta = math.sqrt(beta2)
                ds = 2.0 * u * dt * inv_c  # (UA 1.5b)
                m2b = mach * mach * beta
                den_a = (1.0 - mach) + 0.5 * cna0 * m2b * ab  # 1 / k_alpha (UA 1.11a)
                den_q = (1.0 - mach) + cna0 * m2b * ab  # 1 / k_q (UA 1.11b)
                den_mq = 15.0 * (1.0 - mach) + 1.5 * cna0 * a5b5 * beta * mach * mach  # 7 / k_mq
                tt[_T_U, lane], tt[_T_INV_U, lane], tt[_T_INV_M, lane] = u, 1.0 / u, 1.0 / mach
                tt[_T_BETA, lane], tt[_T_INV_BETA, lane], tt[_T_DS, lane] = beta, 1.0 / beta, ds
                tt[_T_TA, lane] = 0.75 * t_i * (1.0 / den_a)  # (UA 1.10a)
                tt[_T_TQ, lane] = 0.75 * t_i * (1.0 / den_q)  # (UA 1.10b)
                # k_mq^2, k_mq = 7 / (15 (1 - M) + 1.5 C_nalpha A5 b5 beta M^2)
                tt[_T_KMQ2, lane] = 49.0 / (den_mq * den_mq)
                # the decay factors: the low-pass filter, cut-off max(1, U) ... Hz (UA 1.7-1.8),
                tt[_T_LP, lane] = exp_decay(-2.0 * dt * max(1.0, u) * filt * inv_c)
                # exp(-dt / (2 T_alpha)), exp(-dt / (2 T_q)) (UA 1.18b, 1.19b),
                tt[_T_EA, lane] = exp_decay(-_TWO_THIRDS * dt * den_a * inv_t_i)
                tt[_T_EQ, lane] = exp_decay(-_TWO_THIRDS * dt * den_q * inv_t_i)
                # exp(-b1 beta^2 ds / 2), exp(-b2 ...), exp(-b5 ...) (UA 1.15-1.16, 1.26),
                tt[_T_E1, lane] = exp_decay(-0.5 * ds * beta2 * b1)
                tt[_T_E2, lane] = exp_decay(-0.5 * ds * beta2 * b2)
                tt[_T_E5, lane] = exp_decay(-0.5 * b5 * beta2 * ds)
                # exp(-dt / (2 k_mq^2 T_I)) (UA 1.29),
                tt[_T_EMQ, lane] = exp_decay(-0.5 / 49.0 * dt * inv_t_i * den_mq * den_mq)
                # exp(-ds / (2 T_p)) (UA 1.35b), exp(-ds / (2 T_f0)) (UA 1.36b),
                # exp(-ds / (2 T_V0)) (UA 1.47)
                tt[_T_EP, lane] = exp_decay(-0.5 * ds * inv_tp)
                tt[_T_EF0, lane] = exp_decay(-0.5 * ds * inv_tf0)
                tt[_T_EV, lane] = exp_decay(-0.5 * ds * inv_tv0)
                tt[_T_SIN, lane], tt[_T_COS, lane] = sincos_element(alpha_in[i, b])
            for lane in range(n):  # the chain (vectorized)
                b = np.uint64(b0 + lane)  # unsigned: no test of a negative index
                alpha, speed = alpha_in[i, b], speed_in[i, b]
                cl_q, cd_q, cm_q = cl_q_in[i, b], cd_q_in[i, b], cm_q_in[i, b]
                # deviation 2: restart beyond the cut-out
                first = (flag[i, b] == 0) | (abs(alpha) >= cut)
                # (every memory channel is read whether the element restarts or not, each where
                # it is used: a load under a condition would keep the loop scalar)
                m_af, m_q, m_qf = mem[_M_AF, i, b], mem[_M_Q, i, b], mem[_M_QF, i, b]
                m_kaf, m_kqf = mem[_M_KAF, i, b], mem[_M_KQF, i, b]
                m_x1, m_x2, m_x3, m_x4 = (
                    mem[_M_X1, i, b], mem[_M_X2, i, b], mem[_M_X3, i, b], mem[_M_X4, i, b]
                )
                m_kpa, m_kpq, m_k3q, m_k2q = (
                    mem[_M_KPA, i, b], mem[_M_KPQ, i, b], mem[_M_K3Q, i, b], mem[_M_K2Q, i, b]
                )
                m_dp, m_cnpot, m_cnp = mem[_M_DP, i, b], mem[_M_CNPOT, i, b], mem[_M_CNP, i, b]
                m_tauv, m_cnv, m_cv = mem[_M_TAUV, i, b], mem[_M_CNV, i, b], mem[_M_CV, i, b]
                u, inv_u, inv_mach = tt[_T_U, lane], tt[_T_INV_U, lane], tt[_T_INV_M, lane]
                beta, inv_beta = tt[_T_BETA, lane], tt[_T_INV_BETA, lane]
                ds = tt[_T_DS, lane]  # (UA 1.5b)
                cna = cna0 * inv_beta  # C_nalpha_circ
                lp = tt[_T_LP, lane]  # low-pass filter of alpha, q and Kq (UA 1.7-1.8)
                # deviation 2: no jump at the +-pi wrap
                af_prev = alpha if first else _near(m_af, alpha)
                af = lp * af_prev + (1.0 - lp) * alpha
                dalpha0 = af - alpha0
                k_alpha = (af - af_prev) * inv_dt  # (UA 1.7)
                q = k_alpha * c * inv_u
                q_prev = q if first else m_q
                qf_prev = q if first else m_qf
                kaf_prev = 0.0 if first else m_kaf
                kqf_prev = 0.0 if first else m_kqf
                qf = lp * qf_prev + (1.0 - lp) * q
                kaf = qf * u * inv_c
                kq = (q - q_prev) * inv_dt
                kqf = lp * kqf_prev + (1.0 - lp) * kq
                # Non-circulatory (impulsive) terms (UA 1.10-1.19, 1.29).
                t_alpha, t_q = tt[_T_TA, lane], tt[_T_TQ, lane]  # (UA 1.10a, 1.10b)
                eh = tt[_T_EA, lane]  # exp(-dt / (2 T_alpha))
                # (UA 1.18b)
                kpa = _lag(0.0 if first else m_kpa, eh * eh, eh, kaf, kaf_prev)
                cn_alpha_nc = 4.0 * t_alpha * (kaf - kpa) * inv_mach  # (UA 1.18a)
                eh = tt[_T_EQ, lane]  # exp(-dt / (2 T_q))
                # (UA 1.19b)
                kpq = _lag(0.0 if first else m_kpq, eh * eh, eh, kqf, kqf_prev)
                cn_q_nc = -t_q * (kqf - kpq) * inv_mach  # (UA 1.19a)
                cn_aq_nc = cn_alpha_nc + cn_q_nc  # (UA 1.17)
                # Circulatory terms: shed-wake deficiencies (UA 1.13-1.16).
                e1, e2 = tt[_T_E1, lane], tt[_T_E2, lane]
                d_af = af - af_prev
                d_qf = qf - qf_prev
                x1 = (0.0 if first else m_x1) * e1 * e1 + a1 * d_af * e1  # (UA 1.15a)
                x2 = (0.0 if first else m_x2) * e2 * e2 + a2 * d_af * e2  # (UA 1.15b)
                alpha_e = dalpha0 - x1 - x2  # (UA 1.14)
                cn_aq_circ = cna * alpha_e  # (UA 1.13)
                x3 = (0.0 if first else m_x3) * e1 * e1 + a1 * d_qf * e1  # (UA 1.16a)
                x4 = (0.0 if first else m_x4) * e2 * e2 + a2 * d_qf * e2
                cn_q_circ = 0.5 * cna * qf - x3 - x4  # (UA 1.16)
                e5 = tt[_T_E5, lane]
                k3q = (0.0 if first else m_k3q) * e5 * e5 + a5 * d_qf * e5  # (UA 1.26)
                cm_q_circ = -cna0 * (qf - k3q) * c * (inv_beta * inv_u / 16.0)  # (UA 1.25)
                cn_pot = cn_aq_circ + cn_aq_nc  # (UA 1.20)
                k_mq2 = tt[_T_KMQ2, lane]
                eh = tt[_T_EMQ, lane]  # exp(-dt / (2 k_mq^2 T_I))
                # (UA 1.29)
                k2q = _lag(0.0 if first else m_k2q, eh * eh, eh, kqf, kqf_prev)
                cm_q_nc = -_SEVEN_TWELFTHS * k_mq2 * t_i * (kqf - k2q) * inv_mach  # (UA 1.29)
                cc_pot = cna * alpha_e * alpha  # González: alpha in place of tan(alpha_e + alpha0)
                # Leading-edge pressure lag (UA 1.35).
                cn_pot_prev = cn_pot if first else m_cnpot
                eh = tt[_T_EP, lane]
                # (UA 1.35b)
                dp = _lag(0.0 if first else m_dp, eh * eh, eh, cn_pot, cn_pot_prev)
                cn_prime = cn_pot - dp  # (UA 1.35a)
                # Trailing-edge separation at the lagged angle (UA 1.34, 1.36).
                # (UA 1.34): C_n' / C_nalpha_circ + alpha0
                alpha_f = cn_prime * beta * inv_cna + alpha0
                ia, wa = _grid_point(alpha_f, n_alpha)
                fp, fpc, fpm = _separation_points(
                    table[ia, 0] + wa * (table[ia + 1, 0] - table[ia, 0]),
                    table[ia, 1] + wa * (table[ia + 1, 1] - table[ia, 1]),
                    table[ia, 2] + wa * (table[ia + 1, 2] - table[ia, 2]),
                    alpha_f, alpha0, cna, cd0, cm0,
                )
                e0 = tt[_T_EF0, lane]  # T_fc = T_fm = T_f0 (sigma1c = sigma1m = 1)
                dfc = _lag(mem[_M_DFC, i, b], e0 * e0, e0, fpc, mem[_M_FPC, i, b])
                dfm = _lag(mem[_M_DFM, i, b], e0 * e0, e0, fpm, mem[_M_FPM, i, b])
                sigma = mem[_M_SIG, i, b]  # exp(-ds / (2 T_f)) = e0^sigma1, sigma1 in {0.5, 1, 2}
                eh = e0 if sigma == 1.0 else (e0 * e0 if sigma == 2.0 else math.sqrt(e0))
                # (UA 1.36b), T_f = T_f0 / sigma1
                df = _lag(mem[_M_DF, i, b], eh * eh, eh, fp, mem[_M_FP, i, b])
                df = 0.0 if first else df
                dfc = 0.0 if first else dfc
                dfm = 0.0 if first else dfm
                fpp = fp - df  # (UA 1.36a)
                fpp_c = fpc - dfc
                fpp_m = fpm - dfm
                root = math.sqrt(max(fpp, 0.0))  # deviation 3: f'' >= 0 under the root
                kirchhoff = ((1.0 + 2.0 * root) * _ONE_THIRD) ** 2
                cn_fs = cn_aq_nc + cn_q_circ + cn_aq_circ * kirchhoff  # (UA 1.39), Gonzalez
                # Vortex lift (UA 1.47-1.52).
                c_v = cn_aq_circ * (1.0 - kirchhoff)  # (UA 1.50), Gonzalez
                tau_v = 0.0 if first else m_tauv
                eh = tt[_T_EV, lane]  # T_V = T_V0 (sigma3 = 1, González)
                if (tau_v > t_vl) & (kaf * dalpha0 > 0.0):
                    cn_v = m_cnv * eh * eh * eh * eh  # exp(-2 ds / T_V), González
                else:
                    cn_v = _lag(m_cnv, eh * eh, eh, c_v, m_cv)  # (UA 1.47)
                # deviation 1: vortex lift of the sign of alpha_e (OpenFAST: >= 0)
                cn_v = 0.0 if first | (cn_v * alpha_e < 0.0) else cn_v
                # Outputs (UA 1.53, 1.40, 1.2, 1.45, 1.57).
                cn = cn_fs + cn_v if tau_v > 0.0 else cn_fs  # (UA 1.53)
                cc = cc_pot * (math.sqrt(max(fpp_c, 0.0)) - GONZALEZ_FACTOR)  # (UA 1.40), eta_e = 1
                sa, ca = tt[_T_SIN, lane], tt[_T_COS, lane]
                cl = cn * ca + cc * sa  # (UA 1.2a)
                cd = cn * sa - cc * ca + cd0  # (UA 1.2b)
                cm_common = cm_q_circ - 0.25 * cn_alpha_nc + cm_q_nc  # (UA 1.27) with 1.25, 1.29
                cm = cm0 + cn_fs * fpp_m + cm_common  # (UA 1.45), Gonzalez
                cos_v = sincos_element(math.pi * tau_v * inv_tvl)[1]
                cm = cm + -xcp * (1.0 - cos_v) * cn_v if tau_v > 0.0 else cm  # (UA 1.57)
                # Other states for the next step (UA_UpdateDiscOtherState, González branch).
                t_sh = 2.0 * (1.0 - fpp) * inv_stsh  # (UA 1.54)
                lesf = (cn_prime > cn1) | (cn_prime < cn2)
                tesf = abs(cn_prime) > abs(0.0 if first else m_cnp)
                vrtx = (tau_v <= t_vl) & (tau_v > 0.0)
                if tesf & (not lesf) & (not vrtx):
                    sigma1 = 1.0
                elif (tau_v < t_vl) & (tau_v > 0.001) & tesf:
                    sigma1 = 2.0
                elif lesf:
                    sigma1 = 2.0 if tesf else 1.0
                elif not tesf:
                    sigma1 = 0.5
                else:
                    sigma1 = 1.0
                tau_next = tau_v + ds  # (UA 1.51)
                shed = (tau_next >= t_vl + t_sh) & tesf
                tau_next = tau_next - (t_vl + t_sh) if shed else tau_next
                if (((not lesf) & (not vrtx)) | ((not tesf) & (tau_v < 0.0001))
                        | ((not tesf) & (tau_v + ds > 2.0 * t_vl))):
                    tau_next = 0.0
                # Blend to the static polar: at large |alpha| and at low speed (UA_BlendSteady).
                # Here the weight where it is 0 or 1; where it lies between (the blend bands,
                # marked), the loop after this one blends with the half cosine, which needs the
                # C library's cosine: a call in this loop would keep it scalar.
                out[_S_CL, lane], out[_S_CD, lane], out[_S_CM, lane] = cl, cd, cm
                abs_alpha, abs_speed = abs(alpha), abs(speed)
                weight = 0.0 if (abs_alpha >= cut) | (abs_speed <= MIN_SPEED) else 1.0
                band = ((abs_alpha > cut_lo) & (abs_alpha < cut)) | (
                    (abs_speed > MIN_SPEED) & (abs_speed < 1.0))
                # the first step gives the static coefficients (UA_CalcOutput FirstPass)
                weight = 0.0 if first else weight
                out[_S_BAND, lane] = 1.0 if band & (not first) & (weight != 0.0) else 0.0
                cl = weight * cl + (1.0 - weight) * cl_q
                cd = weight * cd + (1.0 - weight) * cd_q
                cm = weight * cm + (1.0 - weight) * cm_q
                out[_M_AF, lane] = af
                out[_M_Q, lane] = q
                out[_M_QF, lane] = qf
                out[_M_KAF, lane] = kaf
                out[_M_KQF, lane] = kqf
                out[_M_X1, lane], out[_M_X2, lane] = x1, x2
                out[_M_X3, lane], out[_M_X4, lane] = x3, x4
                out[_M_KPA, lane] = kpa
                out[_M_KPQ, lane] = kpq
                out[_M_K3Q, lane] = k3q
                out[_M_K2Q, lane] = k2q
                out[_M_DP, lane], out[_M_CNPOT, lane], out[_M_CNP, lane] = dp, cn_pot, cn_prime
                out[_M_DF, lane], out[_M_DFC, lane], out[_M_DFM, lane] = df, dfc, dfm
                out[_M_FP, lane], out[_M_FPC, lane], out[_M_FPM, lane] = fp, fpc, fpm
                out[_M_TAUV, lane] = tau_next
                out[_M_CNV, lane] = cn_v
                out[_M_CV, lane] = c_v
                out[_M_SIG, lane] = sigma1
                out[_M_CL, lane], out[_M_CD, lane], out[_M_CM, lane] = cl, cd, cm
                sep = 1.0 - min(max(fpp, 0.0), 1.0)
                out[_S_SEP, lane] = sep if alpha_e >= 0.0 else -sep
            for lane in range(n):  # the blend bands (rare: scalar)
                if out[_S_BAND, lane] != 0.0:
                    b = b0 + lane
                    weight = (1.0 - _blend_cosine(abs(alpha_in[i, b]), cut_lo, cut)) * (
                        _blend_cosine(abs(speed_in[i, b]), MIN_SPEED, 1.0))
                    out[_M_CL, lane] = weight * out[_S_CL, lane] + (1.0 - weight) * cl_q_in[i, b]
                    out[_M_CD, lane] = weight * out[_S_CD, lane] + (1.0 - weight) * cd_q_in[i, b]
                    out[_M_CM, lane] = weight * out[_S_CM, lane] + (1.0 - weight) * cm_q_in[i, b]
            # the block's results into the output arrays, one array per loop (vectorized)
            for k in range(MEMORY_SIZE):
                for lane in range(n):
                    mem_new[k, i, np.uint64(b0 + lane)] = out[k, lane]
            for lane in range(n):
                sep_new[i, np.uint64(b0 + lane)] = out[_S_SEP, lane]
            for lane in range(n):
                cl_out[i, np.uint64(b0 + lane)] = out[_M_CL, lane]
            for lane in range(n):
                cd_out[i, np.uint64(b0 + lane)] = out[_M_CD, lane]
            for lane in range(n):
                cm_out[i, np.uint64(b0 + lane)] = out[_M_CM, lane]
            for lane in range(n):
                flag_new[i, np.uint64(b0 + lane)] = 1
    return sep_new, flag_new, mem_new, cl_out, cd_out, cm_out


def beddoes_leishman_update(p: BeddoesLeishmanParameters, s, flag, memory, alpha, speed, cl_q,
                            cd_q, cm_q, tau, dt):
    """Advance the Beddoes-Leishman model over dt (the :data:`vawt.dynamic_stall.MODELS` contract).

    Parameters
    ----------
    p : BeddoesLeishmanParameters
        Per-row constants.
    s : numpy.ndarray
        Separation diagnostic sign(alpha_e) (1 - f'') [-], (N_r, N_c).
    flag : numpy.ndarray
        int8: 0 before the first step (the chain starts from rest), 1 after.
    memory : numpy.ndarray
        The chain's memory, by channel (:data:`MEMORY_NAMES` on the first axis), (MEMORY_SIZE,
        N_r, N_c); a memory of another shape is refused (ValueError), among them one of the
        layout element by element, (N_r, N_c, MEMORY_SIZE), that this module had before.
    alpha : numpy.ndarray
        Angle of attack at the end of the step [rad], (N_r, N_c).
    speed : numpy.ndarray
        Relative speed |V| at the end of the step [m/s].
    cl_q, cd_q, cm_q : numpy.ndarray
        Static coefficients at ``alpha``.
    tau : numpy.ndarray
        The Oye time constant (unused here: the chain has its own time constants).
    dt : float
        Step [s] (0: the state unchanged, the coefficients of the last step).

    Returns
    -------
    tuple
        (s, flag, memory, C_L, C_D, C_M) at the end of the step.
    """
    return bl_arrays(
        p.values, p.tables, np.asarray(s, dtype=float), np.asarray(flag, dtype=np.int8),
        np.asarray(memory, dtype=float), np.asarray(alpha, dtype=float),
        np.asarray(speed, dtype=float), np.asarray(cl_q, dtype=float),
        np.asarray(cd_q, dtype=float), np.asarray(cm_q, dtype=float), float(dt),
    )
