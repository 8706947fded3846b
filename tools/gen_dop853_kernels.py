"""Write DOP853's step and dense-output coefficients unrolled for each state size the runtime
uses, from the tableau in tavmodel/_dop853_tableau.py, twice from one description:

  tavmodel/_dop853_kernels.py          the Python runtime's (tavmodel/integrator.py)
  fmu_native/src/tav_dop853_kernels.h  the native FMU's (fmu_native/src/tav_dop853.c)

Why unrolled: the FMU integrates 3 or 5 equations in pure Python, where loops over the stages
and components (a new list per stage and coefficient) cost far more than the arithmetic.
Written out per size, a stage is one expression per component on local floats with the
coefficients as literals: the same method and operations (in scipy's order,
y + h * sum_j a_j k_j), 4-7x cheaper.

Why one description for both languages: the native FMU must return the Python runtime's
doubles bit for bit. Every arithmetic expression below (stage states, new state, error terms
and norm, dense coefficients) is built once, by the same functions, and only spelled in Python
or C syntax (a coefficient is Python's repr or C's exact hex float; k_j[i] is k{j}_{i} or
k{j}[i]); C evaluates + - * / left to right with the grouping written, as Python does, and the
FMU is compiled without contraction into fused multiply-adds (fmu_native/src/tav_fp.h).
Run at development time after tools/gen_dop853_tableau.py; tests/model/test_dop853_kernels.py
checks that both files are what this writes.
"""

from pathlib import Path

from tavmodel import _dop853_tableau as T

ROOT = Path(__file__).resolve().parent.parent

#: (n, m): n equations whose right-hand side reads only y[:m]. The later components are
#: quadratures (distance and ln m are integrals of the others), so their stage values are
#: never formed. (3, 1): dynamics 1 and 2 (v; Delta, ln m); (5, 3): dynamics 3 (v, theta,
#: ln mu; Delta, ln m); (5, 5): dynamics 4 (v, theta, zeta, Delta, ln m: mu needs zeta and ln m,
#: and ln m stays last, where the flight's mass-ratio checks read it; the Delta stage states it
#: forms cost 1 % of a step); (7, 7): dynamics 5 (v, theta, psi, zeta, lam, phi, ln m: every
#: component feeds the rates); (1, 1) and (2, 2) for the textbook problems of the solver's tests.
SIZES = ((3, 1), (5, 3), (5, 5), (7, 7), (1, 1), (2, 2))
#: the sizes the native FMU integrates (its flight's dynamics)
C_SIZES = ((3, 1), (5, 3), (5, 5), (7, 7))
#: C sizes compiled only with their macro defined (none: dynamics 4's (5, 5) was guarded until
#: the native FMU flew level 4)
C_GUARDED = {}
N = T.N_STAGES  # 12 stages; k12 is fun(y_new) (FSAL), k13-k15 serve the dense output only
PY_FILE = ROOT / "tavmodel" / "_dop853_kernels.py"
C_FILE = ROOT / "fmu_native" / "src" / "tav_dop853_kernels.h"


class Python:
    """How the expressions are spelled in Python."""

    @staticmethod
    def lit(c):
        return repr(c)

    @staticmethod
    def k(j, i):
        return f"k{j}_{i}"


class C:
    """How the expressions are spelled in C: coefficients as exact hex floats (a decimal
    constant may be rounded either way by a C compiler; a hex one is exact)."""

    @staticmethod
    def lit(c):
        return float(c).hex()

    @staticmethod
    def k(j, i):
        return f"k{j}[{i}]"


# -- the expressions, for both languages ----------------------------------------------------------


def combo(pairs, i, lang=Python):
    """sum_j c_j k_j[i] over the tableau's non-zero (j, c_j), as source."""
    src = ""
    for j, c in pairs:
        if src:
            src += f" {'-' if c < 0.0 else '+'} {lang.lit(abs(c))} * {lang.k(j, i)}"
        else:
            src = f"{lang.lit(c)} * {lang.k(j, i)}"
    return src


def stage_state(row, i, lang=Python):
    """Component i of a stage's state: y_i + h * (sum_j a_j k_j[i])."""
    return f"y{i} + h * ({combo(row, i, lang)})"


def new_state(i, lang=Python):
    """Component i of the 8th-order solution."""
    return f"y{i} + h * ({combo(T.B, i, lang)})"


def scale(i, lang=Python):
    """atol + max(|y_i|, |y_new_i|) rtol (Python's max: the first argument on ties)."""
    if lang is Python:
        larger = f"max(abs(y{i}), abs(n{i}))"
    else:
        larger = f"py_max(fabs(y{i}), fabs(n{i}))"
    return f"atol + {larger} * rtol"


def error_terms(i, lang=Python):
    """The 5th- and 3rd-order error estimates of component i, scaled by s."""
    return f"({combo(T.E5, i, lang)}) / s", f"({combo(T.E3, i, lang)}) / s"


def sums(n):
    """The squared norms of the two estimates, summed left to right."""
    return (
        " + ".join(f"a{i} * a{i}" for i in range(n)),
        " + ".join(f"b{i} * b{i}" for i in range(n)),
    )


def norm(n, lang=Python):
    """err = h e5 / sqrt((e5 + 0.01 e3) n): Hairer's combined 5(3) norm."""
    count = str(n) if lang is Python else f"{n}.0"
    inner = "e5 + 0.01 * e3" if n == 1 else f"(e5 + 0.01 * e3) * {count}"
    return f"h * e5 / sqrt({inner})"


def dense_terms(i, lang=Python):
    """Component i's interpolant coefficients F0..F6 (d = y_new_i - y_old_i), then y_old_i."""
    k0, k12 = lang.k(0, i), lang.k(N, i)
    fs = ["d", f"h * {k0} - d", f"2.0 * d - h * ({k12} + {k0})"]
    fs += [f"h * ({combo(row, i, lang)})" for row in T.D]
    return fs + [f"y{i}"]


# -- Python ---------------------------------------------------------------------------------------


def names(prefix, n):
    return ", ".join(f"{prefix}{i}" for i in range(n))


def targets(prefix, n):
    """Unpacking targets: 'a0, a1', or 'a0,' for one."""
    return names(prefix, n) + ("," if n == 1 else "")


def stage(k, row, n, m):
    """k = fun(state of the stage), the state holding only the m components fun reads."""
    args = ", ".join(stage_state(row, i) for i in range(m))
    return f"    {targets(f'k{k}_', n)} = fun([{args}])"


def step_source(n, m):
    eqs = "equation" if n == 1 else "equations"
    reads = f", fun reading y[:{m}]" if m < n else ""
    out = [
        f"def step_{n}_{m}(fun, y, f, h, atol, rtol):",
        f'    """One DOP853 trial step of size h from (y, f = fun(y)), {n} {eqs}{reads}.',
        "",
        "    Returns (y_new, err, K): err is the scaled norm of the 5(3) error estimate (inf if",
        '    y_new is not finite), K the stages 1-11, flat, for the dense output."""',
        f"    {targets('y', n)} = y",
        f"    {targets('k0_', n)} = f",
    ]
    out += [stage(s, T.A_ROWS[s], n, m) for s in range(1, N)]
    out += [f"    n{i} = {new_state(i)}" for i in range(n)]
    out += [
        f"    if not ({' and '.join(f'isfinite(n{i})' for i in range(n))}):",
        f"        return [{names('n', n)}], inf, None",
    ]
    for i in range(n):
        a, b = error_terms(i)
        out += [f"    s = {scale(i)}", f"    a{i} = {a}", f"    b{i} = {b}"]
    e5, e3 = sums(n)
    out += [
        f"    e5 = {e5}",
        f"    e3 = {e3}",
        "    if e5 == 0.0 and e3 == 0.0:",
        "        err = 0.0",
        "    elif e5 != e5 or e3 != e3:  # a non-finite stage: reject",
        "        err = inf",
        "    else:",
        f"        err = {norm(n)}",
        f"    return [{names('n', n)}], err, "
        f"({', '.join(names(f'k{s}_', n) for s in range(1, N))})",
        "",
    ]
    return out


def dense_source(n, m):
    """Per component (F0..F6, y_old): scipy's Dop853DenseOutput coefficients, transposed."""
    out = [
        f"def dense_{n}_{m}(fun, y_old, y, f_old, f, K, h):",
        '    """Coefficients of the 7th-order interpolant on the step [y_old, y] of size h."""',
        f"    {targets('y', n)} = y_old",
        f"    {targets('k0_', n)} = f_old",
        f"    {', '.join(names(f'k{s}_', n) for s in range(1, N))} = K",
        f"    {targets(f'k{N}_', n)} = f",
    ]
    out += [stage(N + 1 + s, row, n, m) for s, row in enumerate(T.A_EXTRA_ROWS)]
    rows = []
    for i in range(n):
        out.append(f"    d = y[{i}] - y{i}")
        out.append(f"    r{i} = ({', '.join(dense_terms(i))})")
        rows.append(f"r{i}")
    out += [f"    return [{', '.join(rows)}]", ""]
    return out


def source():
    """The text of tavmodel/_dop853_kernels.py."""
    lines = [
        '"""DOP853 (Hairer, Norsett, Wanner, Solving ODEs I, II.10) unrolled per state size.',
        "",
        "Generated by tools/gen_dop853_kernels.py from tavmodel/_dop853_tableau.py: do not edit.",
        "step_N_M takes one trial step of N equations whose right-hand side reads y[:M];",
        "dense_N_M gives the 7th-order interpolant's coefficients of an accepted step.",
        '"""',
        "from math import inf, isfinite, sqrt",
        "",
        "",
    ]
    for n, m in SIZES:
        lines += step_source(n, m) + [""] + dense_source(n, m) + [""]
    lines += [
        "#: (n, m) -> (step, dense): n equations, the right-hand side reading y[:m]",
        "KERNELS = {",
    ]
    lines += [f"    ({n}, {m}): (step_{n}_{m}, dense_{n}_{m})," for n, m in SIZES]
    lines += ["}", ""]
    return "\n".join(lines)


# -- C --------------------------------------------------------------------------------------------


def c_stage(k, row, m, out_row):
    """fun(ctx, the stage's state (its m components), out_row)."""
    args = ", ".join(stage_state(row, i, C) for i in range(m))
    return f"    fun(ctx, (const double[]){{{args}}}, {out_row});"


def c_locals(prefix, src, n):
    return f"    const double {', '.join(f'{prefix}{i} = {src}[{i}]' for i in range(n))};"


def c_step_source(n, m):
    reads = f", fun reading y[0..{m - 1}]" if m < n else ""
    out = [
        f"/* One DOP853 trial step of size h from (y, f = fun(y)), {n} equations{reads}: y_new,",
        " * the stages 1-11 in K[0..10] for the dense output, and the scaled norm of the 5(3)",
        " * error estimate as the value (INFINITY if y_new is not finite). */",
        f"static double tav_step_{n}_{m}(TavFun fun, const void* ctx, const double* y, "
        "const double* f, double h,",
        "                            double atol, double rtol, double* y_new, "
        "double (*K)[TAV_NMAX])",
        "{",
        c_locals("y", "y", n),
        "    const double* const k0 = f;",
    ]
    out += [f"    double* const k{s} = K[{s - 1}];" for s in range(1, N)]
    out += [c_stage(s, T.A_ROWS[s], m, f"k{s}") for s in range(1, N)]
    out += [f"    const double n{i} = {new_state(i, C)};" for i in range(n)]
    out += [f"    y_new[{i}] = n{i};" for i in range(n)]
    out += [
        f"    if (!({' && '.join(f'isfinite(n{i})' for i in range(n))})) {{",
        "        return INFINITY;",
        "    }",
        "    double s;",
    ]
    for i in range(n):
        a, b = error_terms(i, C)
        out += [
            f"    s = {scale(i, C)};",
            f"    const double a{i} = {a};",
            f"    const double b{i} = {b};",
        ]
    e5, e3 = sums(n)
    out += [
        f"    const double e5 = {e5};",
        f"    const double e3 = {e3};",
        "    if (e5 == 0.0 && e3 == 0.0) {",
        "        return 0.0;",
        "    }",
        "    if (e5 != e5 || e3 != e3) { /* a non-finite stage: reject */",
        "        return INFINITY;",
        "    }",
        f"    return {norm(n, C)};",
        "}",
        "",
    ]
    return out


def c_dense_source(n, m):
    out = [
        "/* Coefficients F[i] = (F0..F6, y_old[i]) of the 7th-order interpolant on the step",
        " * [y_old, y] of size h. */",
        f"static void tav_dense_{n}_{m}(TavFun fun, const void* ctx, const double* y_old, "
        "const double* y,",
        "                            const double* f_old, const double* f, "
        "double (*K)[TAV_NMAX], double h,",
        "                            double (*F)[TAV_NF])",
        "{",
        c_locals("y", "y_old", n),
        "    const double* const k0 = f_old;",
    ]
    used = {j for row in T.A_EXTRA_ROWS + T.D for j, _ in row}  # (k1-k4 serve the step only)
    out += [f"    const double* const k{s} = K[{s - 1}];" for s in range(1, N) if s in used]
    out += [f"    const double* const k{N} = f;"]
    extra = [N + 1 + s for s in range(len(T.A_EXTRA_ROWS))]
    out += [f"    double {', '.join(f'k{k}[TAV_NMAX]' for k in extra)};"]
    out += [c_stage(k, row, m, f"k{k}") for k, row in zip(extra, T.A_EXTRA_ROWS)]
    out.append("    double d;")
    for i in range(n):
        out.append(f"    d = y[{i}] - y{i};")
        out += [f"    F[{i}][{c}] = {term};" for c, term in enumerate(dense_terms(i, C))]
    out += ["}", ""]
    return out


def c_source():
    """The text of fmu_native/src/tav_dop853_kernels.h."""
    lines = [
        "/*",
        " * tav_dop853_kernels.h - DOP853 (Hairer, Norsett, Wanner, Solving ODEs I, II.10) "
        "unrolled per",
        " * state size: the C spelling of tavmodel/_dop853_kernels.py, the same operations in "
        "the same",
        " * order. Generated by tools/gen_dop853_kernels.py from tavmodel/_dop853_tableau.py: "
        "do not edit.",
        " * Included once, by tav_dop853.c (after tav_dop853.h: TavFun, TAV_NMAX, TAV_NF, py_max).",
        " */",
        "#ifndef TAV_DOP853_KERNELS_H",
        "#define TAV_DOP853_KERNELS_H",
        "",
        "#include <math.h>",
        "",
        f"#if TAV_NMAX < {max(n for n, _ in C_SIZES)} || TAV_NF != 8",
        '#error "tav_dop853.h: TAV_NMAX or TAV_NF does not fit the generated kernels"',
        "#endif",
        "",
    ]

    def guarded(size, text, after=("",)):
        macro = C_GUARDED.get(size)
        return [f"#ifdef {macro}", *text, "#endif", *after] if macro else text

    for n, m in C_SIZES:
        lines += guarded((n, m), c_step_source(n, m) + c_dense_source(n, m))
    lines += [
        "/* (n, m) -> (step, dense): n equations, the right-hand side reading y[0..m-1] */",
        "static const struct {",
        "    int n, m;",
        "    double (*step)(TavFun, const void*, const double*, const double*, double, "
        "double, double,",
        "                   double*, double (*)[TAV_NMAX]);",
        "    void (*dense)(TavFun, const void*, const double*, const double*, const double*,",
        "                  const double*, double (*)[TAV_NMAX], double, double (*)[TAV_NF]);",
        "} TAV_KERNELS[] = {",
    ]
    for n, m in C_SIZES:
        lines += guarded((n, m), [f"    {{{n}, {m}, tav_step_{n}_{m}, tav_dense_{n}_{m}}},"], ())
    lines += ["};", "", "#endif", ""]
    return "\n".join(lines)


def main():
    PY_FILE.write_text(source())
    C_FILE.write_text(c_source())


if __name__ == "__main__":
    main()
