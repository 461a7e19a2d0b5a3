"""Numeric arrays of one system, or of a batch of systems of one pattern, for the kernels.

A scheme in increment form (see :mod:`houbolt`, :mod:`newmark`) is described by a
:class:`StepForm`: the step matrix ``mass M + damping C_const + K0 + sum_j k_j b_j b_j^T``
(``C_const = C + B^T diag(c) B`` over the bilateral terms; a unilateral term's stiffness
and damping are added with its contact state by the kernel) and the constant operators
``X``, ``Y``, ``Z`` of the right-hand side ``load_factor f - X x_i + Y y1 + Z y2 - (rank-1
terms)``, where y1, y2 are the scheme's two history vectors. Everything is permuted to the
elimination order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse.csgraph

from geardiag.errors import ParameterError
from geardiag.solve.kernels import CLOCK_NUMBERS, NUMBERS, STATE
from geardiag.solve.structure import Structure, structure
from geardiag.solve.system import VARIABLES, LinearSystem, Solution, check_clock, recording

__all__ = ["StepForm", "layout", "pack", "pack_batch", "outputs", "check_keep", "execute", "solution"]


@dataclass(frozen=True, slots=True)
class StepForm:
    """Coefficients of a scheme's increment form (see module docstring)."""

    mass: float
    damping: float
    load_factor: float
    X: np.ndarray
    Y: np.ndarray
    Z: np.ndarray


def _i64(x) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=np.int64)


def _f64(x) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=np.float64)


def layout(systems: list[LinearSystem], forms: list[StepForm], st: Structure):
    """Index arrays shared by all systems (union patterns), in the elimination order."""
    p = st.perm
    n, m = st.n, systems[0].m
    Bp = [s.B[:, p] for s in systems]
    dofs = [np.flatnonzero(np.any([b[j] != 0 for b in Bp], axis=0)) for j in range(m)]
    # assembly of k_j b_j b_j^T, grouped by factor position
    by_pos: dict[int, list] = {}
    for j in range(m):
        for q1 in dofs[j]:
            for q2 in dofs[j]:
                if q2 <= q1:
                    by_pos.setdefault(st.position[(q1, q2)], []).append((j, q1, q2))
    asm_start, asm_pairs = [0], []
    for pos in range(st.size):
        asm_pairs.extend(by_pos.get(pos, []))
        asm_start.append(len(asm_pairs))
    # b_j by term (projection) and by row (right-hand side)
    b_start, b_dof, bt_rows = [0], [], [[] for _ in range(n)]
    for j in range(m):
        b_dof.extend(dofs[j])
        b_start.append(len(b_dof))
        for q in dofs[j]:
            bt_rows[q].append((j, q))
    bt_start = np.concatenate([[0], np.cumsum([len(r) for r in bt_rows])])
    bt_pairs = [pair for row in bt_rows for pair in row]
    nonzero = {name: np.zeros((n, n), dtype=bool) for name in ("X", "Y", "Z")}
    for f in forms:
        for name in nonzero:
            nonzero[name] |= getattr(f, name)[np.ix_(p, p)] != 0
    nz = nonzero["X"] | nonzero["Y"] | nonzero["Z"]
    mv_row, mv_col = np.nonzero(nz)  # row-major: grouped by row
    mv_start = np.searchsorted(mv_row, np.arange(n + 1))
    # K0 and C (Rayleigh) by row, and the pattern of M^-1 (dense within each connected block of M)
    rk = np.zeros((n, n), dtype=bool)
    rc = np.zeros((n, n), dtype=bool)
    mass = np.zeros((n, n), dtype=bool)
    for s in systems:
        rk |= s.K0[np.ix_(p, p)] != 0
        rc |= s.C[np.ix_(p, p)] != 0
        mass |= s.M[np.ix_(p, p)] != 0
    _, block = scipy.sparse.csgraph.connected_components(mass, directed=False)
    rk_row, rk_col = np.nonzero(rk)
    rc_row, rc_col = np.nonzero(rc)
    mi_row, mi_col = np.nonzero(block[:, None] == block[None, :])
    lengths = [[t.values.size for t in s.tables] for s in systems]
    if any(L != lengths[0] for L in lengths):
        raise ParameterError("tables", lengths, "every scenario of a batch needs tables of the same lengths")
    unilateral = [s.unilateral.tolist() for s in systems]
    if any(u != unilateral[0] for u in unilateral):
        raise ParameterError("unilateral", unilateral, "every scenario of a batch needs the same unilateral terms")
    clock = None if systems[0].clock is None else systems[0].clock.gains.shape[0]
    clock_pairs = []
    if clock is not None:  # the nonzero entries of the load vectors e_q, by row in elimination order
        nz = np.any([s.clock.vectors[:, p] != 0 for s in systems], axis=0)
        clock_pairs = [(q, e) for e in range(n) for q in range(clock) if nz[q, e]]
    length = np.array(lengths[0], dtype=np.int64)
    offset = np.concatenate([[0], np.cumsum(length + 2)[:-1]]).astype(np.int64)
    as_list = lambda a: [int(x) for x in a]  # noqa: E731
    return dict(n=n, m=m, col_start=as_list(st.col_start), col_row=as_list(st.col_row),
                row_start=as_list(st.row_start), row_pos=as_list(st.row_pos), row_col=as_list(st.row_col),
                upd_start=as_list(st.upd_start), upd_left=as_list(st.upd_left), upd_right=as_list(st.upd_right),
                asm_start=asm_start, asm_term=[j for j, _, _ in asm_pairs], asm_pairs=asm_pairs,
                b_start=as_list(b_start), b_dof=as_list(b_dof), bt_start=as_list(bt_start),
                bt_term=[j for j, _ in bt_pairs], bt_pairs=bt_pairs, mv_start=as_list(mv_start),
                mv_row=as_list(mv_row), mv_col=as_list(mv_col), length=as_list(length), offset=as_list(offset),
                unilateral=unilateral[0], rk_row=as_list(rk_row), rk_col=as_list(rk_col),
                rk_start=as_list(np.searchsorted(rk_row, np.arange(n + 1))), rc_row=as_list(rc_row),
                rc_col=as_list(rc_col), rc_start=as_list(np.searchsorted(rc_row, np.arange(n + 1))),
                mi_row=as_list(mi_row), mi_col=as_list(mi_col),
                mi_start=as_list(np.searchsorted(mi_row, np.arange(n + 1))), clock=clock, clock_pairs=clock_pairs,
                **{f"mv_{name.lower()}_nonzero": [bool(v) for v in nonzero[name][mv_row, mv_col]]
                   for name in nonzero})


def _values(system: LinearSystem, form: StepForm, st: Structure, lay: dict) -> dict:
    """Numeric arrays of one system on the shared layout."""
    p = st.perm
    A = form.mass * system.M + form.damping * system.constant_damping() + system.K0
    Bp = system.B[:, p]
    rows, cols = np.array(lay["mv_row"], dtype=np.int64), np.array(lay["mv_col"], dtype=np.int64)
    Xp, Yp, Zp = (F[np.ix_(p, p)] for F in (form.X, form.Y, form.Z))
    table_values = np.concatenate([np.concatenate([t.values, np.resize(t.values, 2)]) for t in system.tables])
    b_val = [Bp[j, q] for j in range(system.m) for q in lay["b_dof"][lay["b_start"][j]:lay["b_start"][j + 1]]]
    rk_rows, rk_cols = np.array(lay["rk_row"], dtype=np.int64), np.array(lay["rk_col"], dtype=np.int64)
    rc_rows, rc_cols = np.array(lay["rc_row"], dtype=np.int64), np.array(lay["rc_col"], dtype=np.int64)
    mi_rows, mi_cols = np.array(lay["mi_row"], dtype=np.int64), np.array(lay["mi_col"], dtype=np.int64)
    Minv = np.linalg.inv(system.M)[np.ix_(p, p)]
    clock = system.clock
    timing = {} if clock is None else {
        "knot": np.array([clock.step, 1.0 / clock.step, 0.5 * (1.0 / clock.step), clock.knots], dtype=float),
        "tau_knots": clock.tau, "rate_knots": clock.rate, "gain_knots": clock.gains.ravel(),
        "clock_load": np.array([clock.vectors[q, p[e]] for q, e in lay["clock_pairs"]], dtype=float)}
    return timing | dict(
        a_const=st.lower(A),
        values=table_values,
        table=np.ravel(np.column_stack([lay["length"], lay["offset"]])).astype(float),  # each table's length, offset
        rate=np.array([t.rate for t in system.tables], dtype=float),
        phase=np.array([t.phase for t in system.tables], dtype=float),
        asm_coef=np.array([Bp[j, q1] * Bp[j, q2] for j, q1, q2 in lay["asm_pairs"]], dtype=float),
        b_val=np.array(b_val, dtype=float),
        bt_val=np.array([Bp[j, q] for j, q in lay["bt_pairs"]], dtype=float),
        c=system.term_damping.astype(float),
        mv_x=Xp[rows, cols], mv_y=Yp[rows, cols], mv_z=Zp[rows, cols],
        load=form.load_factor * system.load[p],
        minv=Minv[mi_rows, mi_cols], rk_k=system.K0[np.ix_(p, p)][rk_rows, rk_cols],
        rk_c=system.C[np.ix_(p, p)][rc_rows, rc_cols], f0=system.load[p].astype(float),
    )


def pack(system: LinearSystem, form: StepForm, st: Structure) -> tuple[dict, tuple]:
    """Layout and numbers (in ``kernels.NUMBERS`` order) of one system."""
    lay = layout([system], [form], st)
    v = _values(system, form, st, lay)
    return lay, tuple(_f64(v[name]) for name in _numbers(lay))


def _numbers(lay: dict) -> tuple[str, ...]:
    """The kernel's number arrays: ``kernels.NUMBERS``, and ``kernels.CLOCK_NUMBERS`` with a clock."""
    return NUMBERS + (CLOCK_NUMBERS if lay["clock"] is not None else ())


def pack_batch(systems: list[LinearSystem], forms: list[StepForm], st: Structure) -> tuple[dict, tuple]:
    """Layout and numbers of several systems of one pattern, (scenario, entry) arrays."""
    lay = layout(systems, forms, st)
    vals = [_values(s, f, st, lay) for s, f in zip(systems, forms)]
    return lay, tuple(np.ascontiguousarray(np.stack([v[name] for v in vals]), dtype=float) for name in _numbers(lay))


def check_keep(keep) -> tuple[str, ...]:
    keep = tuple(keep)
    bad = [k for k in keep if k not in VARIABLES]
    if bad or not keep:
        raise ParameterError("keep", list(keep), f"each entry must be one of {', '.join(VARIABLES)}")
    return keep


def outputs(keep: tuple[str, ...], samples: int, n: int, m: int, scenarios: int | None = None) -> tuple:
    """Output arrays (x, v, force, stiffness); a variable not kept gets a zero-length array."""
    lead = () if scenarios is None else (scenarios,)
    shapes = {"displacement": n, "velocity": n, "force": m, "stiffness": m}
    return tuple(np.zeros(lead + (samples if name in keep else 0, shapes[name])) for name in VARIABLES)


CHUNK = 1 << 18  # steps per kernel call: the progress callback runs between calls


def execute(method: str, lay: dict, numbers: tuple, state: tuple, first: int, steps: int, dt: float, start: int,
            every: int, outs: tuple, order: np.ndarray, progress=None, batch: bool = False) -> None:
    """Run the compiled kernel of ``method`` from step ``first`` to ``steps`` in chunks.

    ``order[e]`` is the original index of the kernel's entry e: samples are written in
    the original order.
    """
    from geardiag.solve import kernels  # the generated kernels, compiled on first use

    module = kernels.kernel(method, lay)
    run = module.run_batch if batch else module.run_single
    b_start, b_dof = _i64(lay["b_start"]), _i64(lay["b_dof"])
    for i0 in range(first, steps, CHUNK):
        i1 = min(steps, i0 + CHUNK)
        run(i0, i1, float(dt), *state, *numbers, b_start, b_dof, _i64(order), int(start), int(every), *outs)
        if progress is not None:
            progress(i1, steps)


def solution(outs: tuple, keep: tuple[str, ...], samples: np.ndarray, dt: float, method: str, steps: int = 0,
             separated=None, ambiguous=None) -> Solution:
    """The recorded arrays as a :class:`Solution` (None for a variable not kept)."""
    return Solution(time=samples * dt, step=samples, method=method, dt=dt, steps=steps, separated=separated,
                    ambiguous=ambiguous, **{name: out if name in keep else None for name, out in zip(VARIABLES, outs)})


def drive(method: str, form, systems, dt: float, steps: int, x0, v0, output_every: int, output_start: int, keep,
          progress, batch: bool, first: int, initial, record) -> Solution:
    """Run one scheme's compiled kernel on one system or a batch of one sparsity pattern.

    The scheme supplies ``form(system, dt)`` (its step matrices), ``first`` (the first step
    the kernel takes), ``initial(q, system, x0, v0, perm)`` (the kernel's state arrays for
    scenario q, in elimination order) and ``record(q, system, x0, v0, samples, outs, keep,
    scenario)`` (samples the scheme computes before the kernel starts).
    """
    keep = check_keep(keep)
    samples = recording(steps, output_every, output_start)
    systems = list(systems)
    S, n, m = len(systems), systems[0].n, systems[0].m
    check_clock(systems, dt, steps)
    x0 = np.zeros((S, n)) if x0 is None else np.asarray(x0, dtype=float).reshape(S, n)
    v0 = np.zeros((S, n)) if v0 is None else np.asarray(v0, dtype=float).reshape(S, n)
    st = structure(systems)
    forms = [form(s, dt) for s in systems]
    p = st.perm
    state = [initial(q, system, x0[q], v0[q], p) for q, system in enumerate(systems)]
    if not batch:
        lay, numbers = pack(systems[0], forms[0], st)
        state = tuple(np.ascontiguousarray(a, dtype=float) for a in state[0])
        outs = outputs(keep, samples.size, n, m)
        scenarios = [None]
    else:
        lay, numbers = pack_batch(systems, forms, st)
        state = tuple(np.ascontiguousarray(np.stack([s[i] for s in state]), dtype=float) for i in range(len(state[0])))
        outs = outputs(keep, samples.size, n, m, scenarios=S)
        scenarios = range(S)
    for q, scenario in enumerate(scenarios):
        record(q, systems[q], x0[q], v0[q], samples, outs, keep, scenario)
    execute(method, lay, numbers, state, first, steps, dt, output_start, output_every, outs, p, progress,
            batch=batch)
    names = STATE[method]
    separated, ambiguous = state[names.index("LOST")].copy(), state[names.index("NC")].copy()
    return solution(outs, keep, samples, dt, method, steps, separated, ambiguous[:, 0] if batch else ambiguous)
