"""Compiled step loops of the Houbolt and Newmark-family schemes (numba), one per sparsity structure.

The schemes, their start procedures and their sources are in :mod:`geardiag.solve.houbolt`,
:mod:`geardiag.solve.newmark` and :mod:`geardiag.solve.fox_goodwin`; this module runs their
increment forms fast. Per step (Fox-Goodwin first computes the acceleration a_i = M^-1 (f -
C v_i - K_i x_i) with a precomputed M^-1, which its right-hand side and velocity need):

1. k_j(t_{i+1}) from each periodic table (linear interpolation, periodic wrap);
2. each entry of A = A_const + sum_j k_j b_j b_j^T, assembled and factorised in one
   left-looking LDL^T pass over the symbolic factor of :mod:`geardiag.solve.structure`;
3. the right-hand side row by row, fused with the forward substitution, then the
   backward substitution, for the increment d_{i+1} = x_{i+1} - x_i;
4. the state update, and a sample every ``every`` steps from step ``start``.

Unilateral terms (contact loss, :mod:`geardiag.solve.system`): their stiffness and damping
enter steps 2 and 3 multiplied by their contact state g_j (0.0 or 1.0, no branch); after
the solve each term's new deflection and rate give the states the solution implies,
``g = ((s > 0) & (k s + c s' > 0)) * 1.0``, and where any differs the step is solved again
with them; a state that has changed twice in the step is taken open (the same rule as
:func:`geardiag.solve.system.settle`, which bounds the solves). Only at a contact change
does this cost a second solve. A structure without unilateral terms gets the straight
code with no loop.

The index arrays of the symbolic factorisation are turned into straight-line source
code here (one statement per factor entry, substitution row and table), so the compiled
loop has no inner loops, no index loads and keeps its intermediate values in registers;
a generic loop over the same index arrays spends most of its time on loop control of its
many 0-3 element inner loops (2 M steps/s against 5+ M on the reference drivetrain).
The numbers (matrices, tables, and each table's length and offset) stay arrays, so one
compiled kernel serves every drivetrain with the same structure, whatever its tables' lengths
(a fault's table spans its gear's turn: a grid with faults on seven gears used to compile seven
kernels of a few seconds each).

Two entry points: ``run_single`` (one scenario) and ``run_batch``, which runs
``run_single`` on every scenario of a batch in parallel threads (``prange``), each
scenario's arrays a row of (scenario, entry) arrays, so a batch scenario does exactly the
operations of a single run. (Lanes of scenarios in SIMD registers were tried: numba
leaves LLVM's SLP vectoriser off, the loop vectoriser gives up on the table gathers, and
the body is too long to unroll across lanes, so lanes ran slower than this.)

The generated source is written once to ``$NUMBA_CACHE_DIR/geardiag-kernels/`` under a
name that hashes its text, so numba's on-disk cache (keyed by file and modification time)
is valid across processes and never stale.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
from pathlib import Path

__all__ = ["STATE", "NUMBERS", "CLOCK_NUMBERS", "SCHEMES", "kernel", "source"]

VERSION = "5"  # bump when the generated code changes meaning

SCHEMES = {"houbolt": None, "newmark": 0.25, "fox-goodwin": 1 / 12}  # method -> Newmark beta (gamma = 1/2)
STATE = {  # per-scenario state arrays of each scheme, (entries,) or (scenario, entries)
    # x_i, d_i, d_{i-1}, d_{i-2}, B x_i, k(t_i), contact states, steps out of contact, ambiguous steps
    "houbolt": ("X", "D1", "D2", "D3", "S", "K", "G", "LOST", "NC"),
    "newmark": ("X", "V", "S", "K", "G", "LOST", "NC"),  # x_i, v_i, B x_i, k(t_i), as above
    "fox-goodwin": ("X", "V", "S", "K", "G", "LOST", "NC"),
}
# values: each periodic table and then its first two entries; table: each one's length and offset in values,
# [L_0, o_0, L_1, o_1, ...] (no constant of the source: one kernel serves tables of any length); minv, rk_k, rk_c,
# f0: M^-1, K0 and C (Rayleigh) on their patterns and the load, for the acceleration a_i of a Newmark scheme with
# beta != 1/4 (geardiag.solve.newmark, mu != 0)
NUMBERS = ("a_const", "values", "table", "rate", "phase", "asm_coef", "b_val", "bt_val", "c", "mv_x", "mv_y", "mv_z",
           "load", "minv", "rk_k", "rk_c", "f0")
# a clock (geardiag.solve.clock, variable speed): [h, 1/h, 1/(2h), K], tau_k, r_k, g_q at the knots (Q x (K + 1),
# row-major), the nonzero entries of the load vectors e_q in elimination order; only in a kernel made for a clock
CLOCK_NUMBERS = ("knot", "tau_knots", "rate_knots", "gain_knots", "clock_load")


def _sum(terms: list[str]) -> str:
    """Signed terms ("+ a * b", "- c * d") joined; empty for none."""
    return " ".join(terms)


def _body(method: str, lay: dict) -> tuple[list[str], list[str], list[str]]:
    """Statements before the loop, statements of one step, and the constants they read, from the layout."""
    n, m = lay["n"], lay["m"]
    beta = SCHEMES[method]
    houbolt = beta is None
    unilateral = [j for j in range(m) if lay["unilateral"][j]]
    uni = set(unilateral)
    b_start, b_dof = lay["b_start"], lay["b_dof"]
    used: list[str] = []

    def c(name, idx):  # a number of the system, read once before the loop
        used.append(f"{name}_{idx} = {name}[{idx}]")
        return f"{name}_{idx}"

    def st(name, idx):  # a state entry
        return f"{name}[{idx}]"

    def project(j, vector):  # b_j . vector, vector a name prefix (x, v, d1_, z, ...)
        terms = [f"{c('b_val', u)} * {vector}{b_dof[u]}" for u in range(b_start[j], b_start[j + 1])]
        return " + ".join(terms) if terms else "0.0"

    if not houbolt:
        lam, mu = 1 / (2 * beta) - 1, 1 - 1 / (4 * beta)  # geardiag.solve.newmark.coefficients
    out = []
    clocked = lay.get("clock") is not None
    gains = lay["clock"] if clocked else 0
    clock_rows = [[] for _ in range(n)]  # per row p: (q, index into clock_load)
    for u, (q, p) in enumerate(lay.get("clock_pairs", [])):
        clock_rows[p].append((q, u))

    def clock_at(time, tag, with_tau):  # geardiag.solve.clock.Clock.time and .gain, the same operations
        lines = [f"kn_i{tag} = min(int({time} * knot_inv), knot_last)", f"kn_s{tag} = {time} - kn_i{tag} * knot_h"]
        if with_tau:
            lines += [f"kn_r{tag} = rate_knots[kn_i{tag}]",
                      (f"tau = tau_knots[kn_i{tag}] + kn_s{tag} * (kn_r{tag} + (rate_knots[kn_i{tag} + 1] - kn_r{tag}) "
                       f"* kn_s{tag} * knot_half)")]
        if gains:
            lines.append(f"kn_w{tag} = kn_s{tag} * knot_inv")
            for q in range(gains):
                at = f"{q} * knot_stride + kn_i{tag}"
                lines += [f"kn_lo = gain_knots[{at}]",
                          f"kn_g{tag}{q} = kn_lo + kn_w{tag} * (gain_knots[{at} + 1] - kn_lo)"]
        return lines

    if clocked:  # tau(t_{i+1}) and g_q(t_{i+1}); the Newmark schemes also need g_q(t_i)
        out += clock_at("t", "n", True)
        if not houbolt and gains:
            out.append("tp = i * dt")
            out += clock_at("tp", "p", False)
        for q in range(gains):  # the load's gain on the right-hand side: f_{i+1}, or f_{i+1} + lambda f_i
            out.append(f"kn_f{q} = kn_gn{q}" if houbolt else f"kn_f{q} = kn_gn{q} + {lam!r} * kn_gp{q}")
    for e in range(n):
        out.append(f"x{e} = {st('X', e)}")
        if houbolt:
            out.append(f"d1_{e} = {st('D1', e)}")
            out.append(f"d2_{e} = {st('D2', e)}")
        else:
            out.append(f"v{e} = {st('V', e)}")
    for j in range(m):
        # the table's length and offset in ``values`` are numbers, not constants of the source: a fault's table
        # (its gear's period) is as long as its case makes it, and one kernel serves every length. Each table is
        # followed by its first two values, so a phase that rounds up to the end (pos = L) reads the table's
        # start with w = 0, with no clamp (a clamp read from a number cost 20 % of the step)
        used += [f"tl_{j} = table[{2 * j}]", f"to_{j} = int(table[{2 * j + 1}])"]
        out += [
            f"s{j} = {st('S', j)}",
            f"ph = {c('phase', j)} + {c('rate', j)} * {'tau' if clocked else 't'}",
            f"pos = (ph - np.floor(ph)) * tl_{j}",
            "i0 = int(pos)",
            "w = pos - i0",
            f"lo = values[to_{j} + i0]",
            f"k{j} = lo + w * (values[to_{j} + 1 + i0] - lo)",
        ]
        if j in uni:
            out.append(f"gp{j} = {st('G', j)}")  # the contact state at t_i, and the first guess at t_{i+1}
            out.append(f"g{j} = gp{j}")
            out.append(f"nc{j} = 0")  # changes of g_j in this step
            if houbolt:  # (-7 b.d_i + 2 b.d_{i-1}) / 6dt: the known part of the rate at t_{i+1}, [1] Eq. (27)
                out.append(f"hv{j} = ({-7.0!r} * ({project(j, 'd1_')}) + {2.0!r} * ({project(j, 'd2_')})) * sixth")
            else:
                out.append(f"sv{j} = {project(j, 'v')}")
                out.append(f"kp{j} = {st('K', j)}")
        elif houbolt:
            out.append(f"ks{j} = k{j} * s{j}")
        elif beta == 0.25:
            out.append(f"ks{j} = ({st('K', j)} + k{j}) * s{j}")
        else:
            out.append(f"ks{j} = (k{j} + {lam!r} * {st('K', j)}) * s{j}")
    accelerating = not houbolt and beta != 0.25  # mu != 0: the step needs a_i = M^-1 (f - C v_i - K_i x_i)
    if accelerating:
        bt_start, bt_term = lay["bt_start"], lay["bt_term"]
        rk_start, rk_col = lay["rk_start"], lay["rk_col"]
        mi_start, mi_col = lay["mi_start"], lay["mi_col"]
        for j in range(m):  # the force of term j at t_i, with its contact state there
            if j not in uni:
                out.append(f"sv{j} = {project(j, 'v')}")
                out.append(f"fr{j} = {st('K', j)} * s{j} + {c('c', j)} * sv{j}")
            else:
                out.append(f"fr{j} = gp{j} * (kp{j} * s{j} + {c('c', j)} * sv{j})")
        rc_start, rc_col = lay["rc_start"], lay["rc_col"]
        for p in range(n):  # the residual force f - C v_i - K_i x_i
            terms = [f"- {c('rk_k', u)} * x{rk_col[u]}" for u in range(rk_start[p], rk_start[p + 1])]
            terms += [f"- {c('rk_c', u)} * v{rc_col[u]}" for u in range(rc_start[p], rc_start[p + 1])]
            terms += [f"- fr{bt_term[u]} * {c('bt_val', u)}" for u in range(bt_start[p], bt_start[p + 1])]
            terms += [f"+ kn_gp{q} * {c('clock_load', u)}" for q, u in clock_rows[p]]  # f(t_i)
            out.append(f"r{p} = {c('f0', p)} {_sum(terms)}".rstrip())
        for p in range(n):
            terms = [f"{c('minv', u)} * r{mi_col[u]}" for u in range(mi_start[p], mi_start[p + 1])]
            out.append(f"acc{p} = {' + '.join(terms) if terms else '0.0'}")
        for j in unilateral:
            out.append(f"sa{j} = {project(j, 'acc')}")
    block = []  # solved again while the contact states change
    for j in unilateral:
        cj = c("c", j)
        if houbolt:
            block.append(f"kk{j} = g{j} * (k{j} + {cj} * hc)")
            block.append(f"ks{j} = g{j} * (k{j} * s{j} + {cj} * hv{j})")
        else:
            block.append(f"kk{j} = g{j} * (k{j} + {cj} * cl)")
            block.append(f"ks{j} = (g{j} * k{j} + {lam!r} * gp{j} * kp{j}) * s{j} "
                         f"- {lam!r} * (g{j} - gp{j}) * {cj} * sv{j}"
                         + (f" + mud * g{j} * {cj} * sa{j}" if accelerating else ""))
    col_start, col_row = lay["col_start"], lay["col_row"]
    asm_start, asm_term = lay["asm_start"], lay["asm_term"]
    upd_start, upd_left, upd_right = lay["upd_start"], lay["upd_left"], lay["upd_right"]

    def entry(e):
        terms = [f"+ {'kk' if asm_term[u] in uni else 'k'}{asm_term[u]} * {c('asm_coef', u)}"
                 for u in range(asm_start[e], asm_start[e + 1])]
        terms += [f"- a{upd_left[u]} * w{upd_right[u]}" for u in range(upd_start[e], upd_start[e + 1])]
        return f"{c('a_const', e)} {_sum(terms)}".rstrip()

    # an entry with no term of its own and only constant updates is the same every step: computed once
    # before the loop (the same operations in the same order, so the same numbers)
    constant: set[int] = set()

    def fixed(e):
        return (asm_start[e] == asm_start[e + 1]
                and all(upd_left[u] in constant and upd_right[u] in constant
                        for u in range(upd_start[e], upd_start[e + 1])))

    pre: list[str] = []
    for q in range(n):  # left-looking LDL^T
        target = pre if fixed(q) else block
        if target is pre:
            constant.add(q)
        target.append(f"a{q} = {entry(q)}")
        target.append(f"inv{q} = 1.0 / a{q}")
        for e in range(n + col_start[q], n + col_start[q + 1]):
            target = pre if q in constant and fixed(e) else block
            if target is pre:
                constant.add(e)
            target.append(f"w{e} = {entry(e)}")
            target.append(f"a{e} = w{e} * inv{q}")
    mv_start, mv_col = lay["mv_start"], lay["mv_col"]
    bt_start, bt_term = lay["bt_start"], lay["bt_term"]
    row_start, row_pos, row_col = lay["row_start"], lay["row_pos"], lay["row_col"]
    history = ("d1_", "d2_") if houbolt else ("v", "acc")  # what the operators Y and Z act on
    has = {name: lay[f"mv_{name}_nonzero"] for name in ("x", "y", "z")}
    for p in range(n):  # right-hand side fused with the forward substitution
        terms = []
        for u in range(mv_start[p], mv_start[p + 1]):
            q = mv_col[u]
            if has["y"][u]:
                terms.append(f"+ {c('mv_y', u)} * {history[0]}{q}")
            if has["z"][u] and (houbolt or accelerating):
                terms.append(f"+ {c('mv_z', u)} * {history[1]}{q}")
            if has["x"][u]:
                terms.append(f"- {c('mv_x', u)} * x{q}")
        terms += [f"- ks{bt_term[u]} * {c('bt_val', u)}" for u in range(bt_start[p], bt_start[p + 1])]
        terms += [f"- a{n + row_pos[u]} * y{row_col[u]}" for u in range(row_start[p], row_start[p + 1])]
        terms += [f"+ kn_f{q} * {c('clock_load', u)}" for q, u in clock_rows[p]]
        block.append(f"y{p} = {c('load', p)} {_sum(terms)}".rstrip())
    for p in range(n - 1, -1, -1):  # backward substitution
        terms = [f"- a{n + e} * z{col_row[e]}" for e in range(col_start[p], col_start[p + 1])]
        block.append(f"z{p} = y{p} * inv{p} {_sum(terms)}".rstrip())
    if unilateral:
        for j in unilateral:  # the states this solution implies
            block.append(f"bz{j} = {project(j, 'z')}")
            block.append(f"sn{j} = s{j} + bz{j}")
            if houbolt:
                block.append(f"svn{j} = {11.0!r} * sixth * bz{j} + hv{j}")
            else:
                block.append(f"svn{j} = {1 - 1 / (2 * beta)!r} * sv{j} + cl * bz{j}"
                             + (f" + mud * sa{j}" if accelerating else ""))
            # after two changes the state is ambiguous and taken open (geardiag.solve.system.settle)
            block.append(f"gn{j} = ((sn{j} > 0.0) & (k{j} * sn{j} + {c('c', j)} * svn{j} > 0.0) & (nc{j} < 2)) * 1.0")
        block.append("changed = " + " + ".join(f"int(gn{j} != g{j})" for j in unilateral))
        again = ["if changed == 0:", "    break"]
        for j in unilateral:
            again.append(f"nc{j} += int(gn{j} != g{j})")
            again.append(f"g{j} = gn{j}")
        # the first solve straight, the loop only where a contact state changed: the usual step has no loop
        out += block
        out.append("if changed != 0:")
        out += ["    " + line for line in again[2:]]
        out.append(f"    for it in range({3 * len(unilateral) + 1}):  # geardiag.solve.system.contact_iterations")
        out += ["        " + line for line in block + again]
    else:
        out += block
    for e in range(n):
        out.append(f"x{e} = x{e} + z{e}")
        out.append(f"{st('X', e)} = x{e}")
        if houbolt:
            out += [f"{st('D3', e)} = d2_{e}", f"{st('D2', e)} = d1_{e}", f"{st('D1', e)} = z{e}"]
        elif beta == 0.25:
            out.append(f"{st('V', e)} = two_over_dt * z{e} - v{e}")
        else:
            out.append(f"{st('V', e)} = {1 - 1 / (2 * beta)!r} * v{e} + cl * z{e} + mud * acc{e}")
    for j in range(m):
        terms = [f"{c('b_val', u)} * x{b_dof[u]}" for u in range(b_start[j], b_start[j + 1])]
        out.append(f"{st('S', j)} = {' + '.join(terms) if terms else '0.0'}")
        out.append(f"{st('K', j)} = k{j}")
    for j in unilateral:
        out.append(f"{st('G', j)} = g{j}")
        out.append(f"{st('LOST', j)} += 1.0 - g{j}")
    if unilateral:
        out.append(f"{st('NC', 0)} += (" + " | ".join(f"(nc{j} >= 2)" for j in unilateral) + ") * 1.0")
    return pre, out, list(dict.fromkeys(used))


_RECORD = '''
@njit(cache=True)
def _record(sample, X, V, S, K, G, c, b_start, b_dof, b_val, order, out_x, out_v, out_f, out_k):
    n = X.shape[0]
    if out_x.shape[0] > 0:
        for e in range(n):
            out_x[sample, order[e]] = X[e]
    if out_v.shape[0] > 0:
        for e in range(n):
            out_v[sample, order[e]] = V[e]
    if out_f.shape[0] > 0:
        for j in range(K.shape[0]):
            sv = 0.0
            for u in range(b_start[j], b_start[j + 1]):
                sv += b_val[u] * V[b_dof[u]]
            out_f[sample, j] = G[j] * (K[j] * S[j] + c[j] * sv) + 0.0  # + 0.0: no -0.0 out of contact
    if out_k.shape[0] > 0:
        for j in range(K.shape[0]):
            out_k[sample, j] = K[j]
'''


def source(method: str, lay: dict) -> str:
    """Python source of the single-scenario and batch kernels for one structure."""
    state = STATE[method]
    numbers = NUMBERS + (CLOCK_NUMBERS if lay.get("clock") is not None else ())
    args = ", ".join(state + numbers)
    ind = " " * 12
    pre, body, used = _body(method, lay)
    n = lay["n"]
    beta = SCHEMES[method]
    if beta is None:
        velocity = [f"V[{e}] = (11.0 * D1[{e}] - 7.0 * D2[{e}] + 2.0 * D3[{e}]) * sixth" for e in range(n)]
        coefficients = ["    hc = 11.0 * sixth  # 11 / 6dt: the damping coefficient of the step matrix"]
    else:
        velocity = []
        coefficients = [f"    cl = {0.5 / beta!r} / dt  # 1 / (2 beta dt): the damping coefficient of the step matrix",
                        f"    mud = {1 - 1 / (4 * beta)!r} * dt  # mu = dt (1 - 1/(4 beta))"]
    lines = [
        f'"""Generated by geardiag.solve.kernels (version {VERSION}) for {method}; do not edit."""',
        "import numpy as np",
        "from numba import njit, prange",
        _RECORD,
        "",
        '@njit(cache=True, error_model="numpy")',
        f"def run_single(i_begin, i_end, dt, {args}, b_start, b_dof, order, start, every, out_x, out_v, out_f,"
        " out_k):",
        "    sixth = 1.0 / (6.0 * dt)",
        "    two_over_dt = 2.0 / dt",
        *coefficients,
        *([f"    V = np.empty({n})"] if beta is None else []),
        *(["    knot_h = knot[0]", "    knot_inv = knot[1]", "    knot_half = knot[2]",
           "    knot_last = int(knot[3]) - 1", "    knot_stride = int(knot[3]) + 1"]
          if lay.get("clock") is not None else []),
        *("    " + u for u in used),
        *("    " + u for u in pre),
        "    nxt = start if start > i_begin else start + ((i_begin - start) // every + 1) * every",
        "    for i in range(i_begin, i_end):",
        "        t = (i + 1) * dt",
        *("        " + s for s in body),
        "        if i + 1 == nxt:",
        *(ind + s for s in velocity),
        "            _record((i + 1 - start) // every, X, V, S, K, G, c, b_start, b_dof, b_val, order, out_x,"
        " out_v, out_f, out_k)",
        "            nxt += every",
        "",
        "",
        '@njit(cache=True, parallel=True, error_model="numpy")',
        f"def run_batch(i_begin, i_end, dt, {args}, b_start, b_dof, order, start, every, out_x, out_v, out_f,"
        " out_k):",
        "    for q in prange(X.shape[0]):",
        f"        run_single(i_begin, i_end, dt, {', '.join(s + '[q]' for s in state + numbers)}, b_start, b_dof,"
        " order, start, every, out_x[q], out_v[q], out_f[q], out_k[q])",
        "",
    ]
    return "\n".join(lines)


_loaded: dict[str, object] = {}


def _directory() -> Path:
    base = os.environ.get("NUMBA_CACHE_DIR")
    return Path(base) / "geardiag-kernels" if base else Path.home() / ".cache" / "geardiag" / "kernels"


def kernel(method: str, lay: dict):
    """The module with ``run_single`` and ``run_batch`` for ``method`` and layout ``lay``."""
    text = source(method, lay)
    digest = hashlib.sha256(text.encode()).hexdigest()[:20]
    if digest in _loaded:
        return _loaded[digest]
    folder = _directory()
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{method}_{digest}.py"
    if not path.exists() or path.read_text() != text:
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(text)
        os.replace(tmp, path)
    name = f"geardiag_kernel_{method}_{digest}"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # numba's cache re-imports a kernel's module by name
    spec.loader.exec_module(module)
    _loaded[digest] = module
    return module
