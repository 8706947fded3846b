"""Translate tavmodel's small pure functions (and a few methods) into C, so that no equation is
typed twice.

Only the narrow subset of Python that tavmodel/equations.py, tavmodel/scales.py and the
isothermal atmosphere are written in is accepted: a docstring, argument checks
(``checks.NAME(...)`` statements), assignments to local names, and one ``return`` of an
arithmetic expression of floats or of a dict or a list of such expressions. Anything else raises
TranslationError naming the function and the construct, so that an equation the translator
cannot carry stops the build instead of diverging.

What each construct becomes:
  * the expression: fully parenthesised C in Python's evaluation order; ``**`` is pow(),
    math.sin is sin(), ... the operations CPython performs on floats, so the C returns the same
    doubles (tests/native/test_native_composition.py checks it on random arguments);
  * a method: a function of the fields it reads (``self.planet.g`` is the parameter
    ``self_planet_g``) and of its arguments; a call of another translated method
    (``self.pressure(...)``, ``self.atmosphere.altitude_from_pressure(...)``) passes the
    callee's fields along;
  * a dict return: one C function per key (``NAME_h`` for ``"h"``);
  * a list return: one C function that writes the items into its last argument, ``double* out``
    (the level-4 rates: one call, the shared terms computed once, as in Python);
  * argument checks: a separate ``NAME_checks(err, size, ...)`` that runs the same checks in C
    (tav_checks.h, the wording of tavmodel.checks) and returns 0 with the message when one
    fails, as the Python function would raise.
The one semantic gap is division by zero, which raises in Python and gives inf or NaN in C;
the C composition guards the only place the Python runtime relies on it (V.11 at u = 1, see
tav_flight.c).
"""

import ast
import inspect
import math
import re
import textwrap

LIBM = {
    "sin": "sin",
    "cos": "cos",
    "exp": "exp",
    "log": "log",
    "sqrt": "sqrt",
    "tan": "tan",
    "atan": "atan",
    "tanh": "tanh",
    "abs": "fabs",
    "fabs": "fabs",
}
BINOPS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/"}
# tavmodel.checks functions with their C twins (tav_checks.h) and how their arguments map
CHECKS = {
    "positive": "tav_check_positive",
    "finite": "tav_check_finite",
    "non_negative": "tav_check_non_negative",
    "in_range": "tav_check_in_range",
}


class TranslationError(ValueError):
    pass


class ListResult(list):
    """The C parameters of a translated function that returns a list (a list of its parameter
    names), with n, the length of the list it writes into its last argument, double* out."""

    def __init__(self, params, n):
        super().__init__(params)
        self.n = n


def c_double(value):
    """A C literal that strtod reads back as exactly this double."""
    value = float(value)
    text = repr(value)
    if text in ("inf", "-inf", "nan"):
        raise TranslationError(f"no C literal for {text}")
    return text if any(c in text for c in ".en") else text + ".0"


def hexfloat(x):
    """An exact C double literal (hex float), +-INFINITY for the infinities."""
    x = float(x)
    if math.isinf(x):
        return "INFINITY" if x > 0 else "(-INFINITY)"
    if math.isnan(x):
        raise ValueError("NaN constant")
    return x.hex()


def c_string(text):
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _attribute_path(node):
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if isinstance(node, ast.Name):
        parts.append(node.id)
        return parts[::-1]
    return None


class Translator:
    """Translates functions one after the other; later ones may call earlier ones.

    field_types maps (class, attribute) to the class of that attribute, for method calls
    through it (Scales.atmosphere is an IsothermalAtmosphere)."""

    def __init__(self, field_types=None):
        self.field_types = dict(field_types or {})
        self.functions = {}  # python function object -> (C name, params)
        self.by_name = {}  # (module, name) -> python function, for plain calls
        self.methods = {}  # (class, name) -> (C name, fields, args)
        self.out = []

    # -- entry points -------------------------------------------------------------------------
    def function(self, func, c_name):
        """Translate a module-level function or a method; returns its C parameter names (or,
        for a dict return, {key: (C name, params)})."""
        src = textwrap.dedent(inspect.getsource(func))
        fn = ast.parse(src).body[0]
        where = f"{func.__module__}.{func.__qualname__}"
        if not isinstance(fn, ast.FunctionDef):
            raise TranslationError(f"{where}: not a function")
        a = fn.args
        if a.vararg or a.kwarg or a.kwonlyargs or a.posonlyargs:
            raise TranslationError(f"{where}: only plain positional parameters are translated")
        # defaults are dropped: every C caller passes every argument
        args = [x.arg for x in a.args]
        cls = None
        if args and args[0] == "self":
            cls = getattr(inspect.getmodule(func), func.__qualname__.split(".")[0])
            args = args[1:]
        fields = self._fields(fn, cls, where) if cls is not None else []
        params = fields + args
        checks, assigns, ret, divisors = self._body(fn, where, cls, params, func.__module__)
        doc = (inspect.getdoc(func) or "").splitlines()
        head = f"/* {where}" + (f": {doc[0]}".replace("*/", "* /") if doc else "") + " */\n"
        sig = ", ".join(f"double {p}" for p in params) or "void"
        if checks:
            body = "".join(f"    if (!{c}) return 0;\n" for c in checks)
            self.out.append(
                head + f"static inline int {c_name}_checks(char* err, size_t size, "
                f"{sig})\n{{\n" + _void_unused(params, body) + body + "    return 1;\n}\n"
            )
        if isinstance(ret, list):  # a list return: one function filling out[0 .. n-1]
            body = "".join(f"    const double {n} = {e};\n" for n, e in assigns) + "".join(
                f"    out[{i}] = {e};\n" for i, e in enumerate(ret)
            )
            out_sig = (sig + ", " if params else "") + "double* out"
            self.out.append(
                head
                + f"static inline void {c_name}({out_sig})\n{{\n"
                + _void_unused(params, body)
                + body
                + "}\n"
            )
            registered = ListResult(params, len(ret))
            self._divides_by_zero(head, c_name, sig, params, assigns, divisors)
        elif isinstance(ret, dict):
            result = {}
            for key, expr in ret.items():
                name = f"{c_name}_{key}"
                body = (
                    "".join(f"    const double {n} = {e};\n    (void){n};\n" for n, e in assigns)
                    + f"    return {expr};\n"
                )
                self.out.append(
                    head
                    + f"static inline double {name}({sig})\n{{\n"
                    + _void_unused(params, body)
                    + body
                    + "}\n"
                )
                result[key] = (name, params)
            registered = result
        else:
            body = (
                "".join(f"    const double {n} = {e};\n" for n, e in assigns)
                + f"    return {ret};\n"
            )
            self.out.append(
                head
                + f"static inline double {c_name}({sig})\n{{\n"
                + _void_unused(params, body)
                + body
                + "}\n"
            )
            self._divides_by_zero(head, c_name, sig, params, assigns, divisors)
            registered = params
        self.functions[func] = (c_name, params)
        if cls is not None:
            self.methods[(cls, fn.name)] = (c_name, fields, args)
        else:
            self.by_name[(func.__module__, fn.name)] = (c_name, params)
        return registered

    def _divides_by_zero(self, head, c_name, sig, params, assigns, divisors):
        """NAME_divides_by_zero: 1 where Python raises ZeroDivisionError (C would divide by
        zero), for the C composition to see it coming."""
        if not divisors:
            return
        body = (
            "".join(f"    const double {n} = {e};\n    (void){n};\n" for n, e in assigns)
            + "    return "
            + " || ".join(f"{d} == 0.0" for d in divisors)
            + ";\n"
        )
        self.out.append(
            head
            + f"static inline int {c_name}_divides_by_zero({sig})\n{{\n"
            + _void_unused(params, body)
            + body
            + "}\n"
        )

    def module(self, module, prefix, names=None):
        """Every function defined in a module (in source order), named prefix + its name.
        Returns {python name: (C name, params)}."""
        funcs = [
            f
            for _, f in inspect.getmembers(module, inspect.isfunction)
            if f.__module__ == module.__name__ and (names is None or f.__name__ in names)
        ]
        funcs.sort(key=lambda f: f.__code__.co_firstlineno)
        return {
            f.__name__: (prefix + f.__name__, self.function(f, prefix + f.__name__)) for f in funcs
        }

    def text(self):
        return "\n".join(self.out)

    # -- the parts ----------------------------------------------------------------------------
    def _fields(self, fn, cls, where):
        """self.a.b fields a method reads (source order, longest paths only), then those of the
        translated methods it calls."""
        found, calls = [], []
        for node in ast.walk(fn):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
                path = _attribute_path(node.func)
                if path and path[0] == "self":
                    calls.append(((node.lineno, node.col_offset), path[1:]))
                    continue
            if isinstance(node, ast.Attribute):
                path = _attribute_path(node)
                if path and path[0] == "self" and len(path) > 1:
                    found.append(((node.lineno, node.col_offset), "_".join(path)))
        method_paths = {"_".join(["self"] + p[:i]) for _, p in calls for i in range(1, len(p) + 1)}
        names = []
        for _, name in sorted(found):
            if name in method_paths or any(o.startswith(name + "_") for _, o in found):
                continue  # a method, or the prefix of a longer path
            if name not in names:
                names.append(name)
        for _, path in sorted(calls):
            for f in self._callee(cls, path, where)[1]:
                if f not in names:
                    names.append(f)
        return names

    def _callee(self, cls, path, where):
        """(C name, the caller's field names it needs, its args) of self.<path>(...)."""
        owner, prefix = cls, "self"
        for attr in path[:-1]:
            owner = self.field_types.get((owner, attr))
            if owner is None:
                raise TranslationError(f"{where}: no type known for self.{'.'.join(path[:-1])}")
            prefix += "_" + attr
        entry = self.methods.get((owner, path[-1]))
        if entry is None:
            raise TranslationError(f"{where}: self.{'.'.join(path)} is not translated (yet)")
        c_name, fields, args = entry
        return c_name, [prefix + f[len("self") :] for f in fields], args

    def _body(self, fn, where, cls, params, fn_module):
        body = fn.body
        if (
            body
            and isinstance(body[0], ast.Expr)
            and isinstance(body[0].value, ast.Constant)
            and isinstance(body[0].value.value, str)
        ):
            body = body[1:]
        names = {p: p for p in params}
        expr = _Expr(where, names, self, cls, fn_module)
        checks, assigns, ret = [], [], None
        for stmt in body:
            if ret is not None:
                raise TranslationError(f"{where}: statements after return")
            check = _check_call(stmt)
            if check is not None:
                if assigns:  # the _checks function sees the arguments only
                    raise TranslationError(f"{where}: a check after an assignment")
                checks.append(self._check(check, expr, where))
            elif (
                isinstance(stmt, ast.Assign)
                and len(stmt.targets) == 1
                and isinstance(stmt.targets[0], ast.Name)
            ):
                local = stmt.targets[0].id
                if local in names:
                    raise TranslationError(f"{where}: {local!r} assigned twice")
                value = expr(stmt.value)
                names[local] = local
                assigns.append((local, value))
            elif isinstance(stmt, ast.Return) and isinstance(stmt.value, ast.Dict):
                ret = {}
                for k, v in zip(stmt.value.keys, stmt.value.values):
                    if not (isinstance(k, ast.Constant) and isinstance(k.value, str)):
                        raise TranslationError(f"{where}: dict keys must be strings")
                    ret[k.value] = expr(v)
            elif isinstance(stmt, ast.Return) and isinstance(stmt.value, ast.List):
                ret = [expr(e) for e in stmt.value.elts]
            elif isinstance(stmt, ast.Return) and stmt.value is not None:
                ret = expr(stmt.value)
            else:
                raise TranslationError(f"{where}: cannot translate statement {ast.dump(stmt)[:80]}")
        if ret is None:
            raise TranslationError(f"{where}: no return")
        return checks, assigns, ret, expr.divisors

    def _check(self, call, expr, where):
        kind = call.func.attr
        if kind not in CHECKS or call.keywords:
            raise TranslationError(f"{where}: check checks.{kind} is not translated")
        args = call.args
        if not (args and isinstance(args[0], ast.Constant) and isinstance(args[0].value, str)):
            raise TranslationError(f"{where}: a check's first argument must be the name")
        rest = [
            expr(a)
            if not (isinstance(a, ast.Constant) and isinstance(a.value, str))
            else c_string(a.value)
            for a in args[1:]
        ]
        if kind in ("positive", "non_negative") and len(rest) == 1:
            rest.append('""')
        return f"{CHECKS[kind]}(err, size, {c_string(args[0].value)}, {', '.join(rest)})"


def _void_unused(params, body):
    """(void) casts for the parameters a body does not read: -Wall -Wextra stay quiet."""
    return "".join(f"    (void){p};\n" for p in params if not _mentions(body, p))


def _mentions(text, name):
    return re.search(rf"(?<![A-Za-z0-9_]){re.escape(name)}(?![A-Za-z0-9_])", text) is not None


def _check_call(stmt):
    """The call of a ``checks.NAME(...)`` statement, or None."""
    if (
        isinstance(stmt, ast.Expr)
        and isinstance(stmt.value, ast.Call)
        and isinstance(stmt.value.func, ast.Attribute)
        and isinstance(stmt.value.func.value, ast.Name)
        and stmt.value.func.value.id == "checks"
    ):
        return stmt.value
    return None


class _Expr:
    """Turns one expression tree into C."""

    def __init__(self, where, names, translator, cls, module_name):
        self.where = where
        self.names = names
        self.tr = translator
        self.cls = cls
        self.module_name = module_name
        self.divisors = []  # every divisor, in evaluation order

    def __call__(self, node):
        method = getattr(self, "_" + type(node).__name__, None)
        if method is None:
            raise TranslationError(f"{self.where}: cannot translate {ast.dump(node)[:80]}")
        return method(node)

    def _BinOp(self, node):
        left, right = self(node.left), self(node.right)
        if isinstance(node.op, ast.Pow):
            return f"pow({left}, {right})"
        op = BINOPS.get(type(node.op))
        if op is None:
            raise TranslationError(f"{self.where}: operator {type(node.op).__name__}")
        if op == "/":
            self.divisors.append(right)
        return f"({left} {op} {right})"

    def _UnaryOp(self, node):
        if isinstance(node.op, ast.USub):
            return f"(-{self(node.operand)})"
        if isinstance(node.op, ast.UAdd):
            return self(node.operand)
        raise TranslationError(f"{self.where}: unary {type(node.op).__name__}")

    def _Constant(self, node):
        if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
            raise TranslationError(f"{self.where}: constant {node.value!r}")
        return c_double(node.value)

    def _Name(self, node):
        if node.id not in self.names:
            raise TranslationError(f"{self.where}: unknown name {node.id!r}")
        return self.names[node.id]

    def _Attribute(self, node):
        path = _attribute_path(node)
        name = "_".join(path or [])
        if path and path[0] == "self" and name in self.names:
            return self.names[name]
        raise TranslationError(f"{self.where}: attribute {'.'.join(path or ['?'])}")

    def _Call(self, node):
        if node.keywords:
            raise TranslationError(f"{self.where}: keyword arguments")
        func = node.func
        args = [self(a) for a in node.args]
        path = _attribute_path(func) if isinstance(func, ast.Attribute) else None
        if path and path[0] == "self":
            c_name, fields, cargs = self.tr._callee(self.cls, path[1:], self.where)
            if len(args) != len(cargs):
                raise TranslationError(
                    f"{self.where}: self.{'.'.join(path[1:])} takes "
                    f"{len(cargs)} arguments (defaults are not translated)"
                )
            return f"{c_name}({', '.join([self.names[f] for f in fields] + args)})"
        if path and len(path) == 2 and path[0] == "math":
            name = path[1]
        elif isinstance(func, ast.Name):
            name = func.id
            known = self.tr.by_name.get((self.module_name, name))
            if known is not None:  # a function of the same module, translated before
                c_name, params = known
                if len(args) != len(params):
                    raise TranslationError(f"{self.where}: {name} takes {len(params)} arguments")
                return f"{c_name}({', '.join(args)})"
        else:
            raise TranslationError(f"{self.where}: call of {ast.dump(func)[:60]}")
        if name in LIBM:
            return f"{LIBM[name]}({', '.join(args)})"
        raise TranslationError(f"{self.where}: call of {name!r}")
