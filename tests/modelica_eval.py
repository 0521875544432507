"""A small evaluator for the flat Modelica models of ``modelica/SpurGear``.

The package is parsed with pymoca's parser and a class is flattened with
``pymoca.tree.flatten``; nothing of pymoca's CasADi back end is used.  This
module then

* evaluates the parameters (with optional overrides) and the start values;
* sorts the flat equations: each equation is solved for the one unknown
  (algebraic variable or ``der(state)``) that is still open, either directly
  (``u = expr``) or, if ``u`` appears elsewhere, by assuming the equation is
  linear in ``u`` (checked numerically at set-up);
* translates the expression tree into Python source (operators,
  if-expressions, relations, ``der``, ``time``, the built-ins in
  ``_FUNCTIONS``) and compiles a right-hand side;
* integrates it with scipy's DOP853 the way a Modelica tool does with events:
  every relation and every ``floor``/``ceil``/``integer``/``mod``/``rem``/``div``
  outside ``noEvent`` is *frozen* while the integrator runs (so the right-hand
  side is smooth); relations that depend on the states get event functions
  (``solve_ivp`` terminal events, crossing in the direction that would change
  the frozen value), after which the integrator restarts; discontinuities that
  depend on time only are handled by breaks given by the caller (the
  integrator restarts at each break) and are checked at both ends of every
  segment, so a missing break is an error, not a silent inaccuracy.

After every restart the frozen values are re-determined from the expression
tree: time-only ones at the middle of the segment, state-dependent ones at a
point slightly ahead of the restart point (``t0 + h``, ``y0 + h*y'``), which
picks the side the trajectory moves to after a crossing.

Only what the SpurGear models need is supported: scalar Real/Integer
variables, equations (no when-equations, algorithms or arrays).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

import pymoca.ast as mast
import pymoca.parser
import pymoca.tree

PACKAGE_DIR = Path(__file__).resolve().parent.parent / "modelica" / "SpurGear"

# Modelica built-in functions -> Python expressions (format with the operands).
_FUNCTIONS = {
    "sin": "_m.sin({0})", "cos": "_m.cos({0})", "tan": "_m.tan({0})",
    "asin": "_m.asin({0})", "acos": "_m.acos({0})", "atan": "_m.atan({0})",
    "atan2": "_m.atan2({0}, {1})", "sinh": "_m.sinh({0})", "cosh": "_m.cosh({0})",
    "tanh": "_m.tanh({0})", "exp": "_m.exp({0})", "log": "_m.log({0})",
    "log10": "_m.log10({0})", "sqrt": "_m.sqrt({0})", "abs": "abs({0})",
    "min": "min({0}, {1})", "max": "max({0}, {1})",
}
# Event-generating functions (frozen during integration) and their live value.
_EVENT_FUNCTIONS = {
    "floor": "float(_m.floor({0}))",
    "ceil": "float(_m.ceil({0}))",
    "integer": "float(_m.floor({0}))",
    "div": "float(_m.trunc(({0})/({1})))",
    "mod": "(({0}) - _m.floor(({0})/({1}))*({1}))",
    "rem": "(({0}) - _m.trunc(({0})/({1}))*({1}))",
    "sign": "(1.0 if ({0}) > 0 else (-1.0 if ({0}) < 0 else 0.0))",
}
_RELATIONS = {"<": "<", "<=": "<=", ">": ">", ">=": ">="}
_BOOL_OPS = {"and": "and", "or": "or"}


class ModelicaEvalError(Exception):
    """A model uses something the evaluator does not support."""


# --------------------------------------------------------------------------
# Loading and flattening
# --------------------------------------------------------------------------

def mo_files(package_dir: Path = PACKAGE_DIR) -> list[Path]:
    """All .mo files; every package.mo before the files it contains.

    ``ast.Tree.extend`` merges only nested classes into an existing class, so a
    package's own declarations (e.g. ``SpurGear.pi``) survive only if its
    package.mo is parsed before any file ``within`` it.
    """
    root = Path(package_dir)

    def key(p: Path):
        rel = p.relative_to(root)
        return (len(rel.parts), p.name != "package.mo", str(rel))

    return sorted(root.rglob("*.mo"), key=key)


def load_package(package_dir: Path = PACKAGE_DIR) -> mast.Tree:
    """Parse every .mo file of the package (raises on any syntax error)."""
    tree = None
    for path in mo_files(package_dir):
        part = pymoca.parser.parse(path.read_text())
        if tree is None:
            tree = part
        else:
            tree.extend(part)
    if tree is None:
        raise ModelicaEvalError(f"no .mo files under {package_dir}")
    return tree


def iter_classes(cls, prefix=""):
    """Yield (dotted name, ast.Class) for every class below ``cls``."""
    for name, sub in cls.classes.items():
        full = f"{prefix}{name}"
        yield full, sub
        yield from iter_classes(sub, full + ".")


def find_class(tree, dotted: str):
    node = tree
    for part in dotted.split("."):
        node = node.classes[part]
    return node


def flatten(tree, class_name: str):
    """Flatten ``class_name``; returns the flat ast.Class."""
    flat = pymoca.tree.flatten(tree, class_name)
    return flat.classes[class_name]


def annotation_value(cls, *path):
    """Value of e.g. annotation(experiment(StopTime=...)) as a Python object."""
    mod = cls.annotation
    for i, name in enumerate(path):
        if mod is None:
            return None
        found = None
        for arg in mod.arguments:
            val = arg.value
            comp = getattr(val, "component", None)
            if comp is not None and comp.name == name:
                found = val
                break
        if found is None:
            return None
        mods = found.modifications
        if i == len(path) - 1:
            for m in mods:
                if isinstance(m, mast.Primary):
                    return m.value
                if isinstance(m, mast.ClassModification):
                    return m
            return None
        mod = next((m for m in mods if isinstance(m, mast.ClassModification)), None)
    return None


def cref_name(ref: mast.ComponentRef) -> str:
    parts = []
    node = ref
    while True:
        parts.append(node.name)
        if not node.child:
            break
        node = node.child[0]
    return ".".join(parts)


def _lookup_constant(tree, dotted: str):
    """Value expression of a package constant, e.g. 'SpurGear.pi'."""
    parts = dotted.split(".")
    node = tree
    for part in parts[:-1]:
        node = node.classes.get(part)
        if node is None:
            return None
    sym = node.symbols.get(parts[-1])
    if sym is None or "constant" not in sym.prefixes:
        return None
    if isinstance(sym.value, mast.Primary) and sym.value.value is not None:
        return sym.value
    # Unflattened symbols keep the binding in their class modification.
    mod = sym.class_modification
    for arg in (mod.arguments if mod is not None else []):
        val = arg.value
        comp = getattr(val, "component", None)
        if comp is not None and getattr(comp, "name", comp) == "value":
            return val.modifications[-1]
    return None


# --------------------------------------------------------------------------
# Expression translation
# --------------------------------------------------------------------------

@dataclass
class _Node:
    """An event-generating sub-expression (relation or discontinuous function)."""

    index: int
    kind: str            # 'rel' or 'fun'
    op: str
    live: str = ""       # Python code of the live value
    g: str = ""          # Python code of the zero-crossing function (relations)
    crefs: set = field(default_factory=set)


class _Translator:
    """Translate pymoca expression trees into Python source strings."""

    def __init__(self, names: dict[str, str], tree):
        self.names = names          # Modelica name -> Python expression
        self.tree = tree
        self.nodes: list[_Node] = []
        self._node_keys: dict[str, int] = {}

    def crefs(self, expr, acc=None):
        acc = set() if acc is None else acc
        if isinstance(expr, mast.ComponentRef):
            acc.add(cref_name(expr))
        elif isinstance(expr, mast.Expression):
            if expr.operator == "der":
                acc.add("der(" + cref_name(expr.operands[0]) + ")")
            else:
                for o in expr.operands:
                    self.crefs(o, acc)
        elif isinstance(expr, mast.IfExpression):
            for o in list(expr.conditions) + list(expr.expressions):
                self.crefs(o, acc)
        return acc

    def code(self, expr, frozen=True) -> str:
        c = self.code
        if isinstance(expr, mast.Primary):
            v = expr.value
            if isinstance(v, bool):
                return "True" if v else "False"
            if isinstance(v, (int, float)):
                return repr(float(v))
            raise ModelicaEvalError(f"unsupported literal {v!r}")
        if isinstance(expr, mast.ComponentRef):
            name = cref_name(expr)
            if name in self.names:
                return self.names[name]
            if name == "time":
                return "t"
            const = _lookup_constant(self.tree, name)
            if const is not None:
                return "(" + self.code(const) + ")"
            raise ModelicaEvalError(f"unknown name {name}")
        if isinstance(expr, mast.IfExpression):
            conds = [c(x, frozen) for x in expr.conditions]
            exprs = [c(x, frozen) for x in expr.expressions]
            out = exprs[-1]
            for cond, val in reversed(list(zip(conds, exprs[:-1]))):
                out = f"({val} if {cond} else {out})"
            return out
        if isinstance(expr, mast.Expression):
            op = expr.operator
            ops = expr.operands
            if isinstance(op, mast.ComponentRef):
                fname = cref_name(op)
                if fname == "noEvent":
                    return c(ops[0], False)
                if fname == "smooth":
                    return c(ops[1], frozen)
                args = [c(x, frozen) for x in ops]
                if fname in _FUNCTIONS:
                    return "(" + _FUNCTIONS[fname].format(*args) + ")"
                if fname in _EVENT_FUNCTIONS:
                    live = "(" + _EVENT_FUNCTIONS[fname].format(*args) + ")"
                    if not frozen:
                        return live
                    node = self._node("fun", fname, live, "", expr)
                    return f"R[{node.index}]"
                raise ModelicaEvalError(f"unsupported function {fname}")
            if op == "der":
                name = "der(" + cref_name(ops[0]) + ")"
                if name not in self.names:
                    raise ModelicaEvalError(f"der() of a non-state: {name}")
                return self.names[name]
            args = [c(x, frozen) for x in ops]
            if op in ("+", "-", "*", "/") and len(args) == 2:
                return f"({args[0]} {op} {args[1]})"
            if op == "-" and len(args) == 1:
                return f"(-{args[0]})"
            if op == "+" and len(args) == 1:
                return args[0]
            if op == "^":
                return f"({args[0]} ** {args[1]})"
            if op in _BOOL_OPS:
                return f"({args[0]} {_BOOL_OPS[op]} {args[1]})"
            if op == "not":
                return f"(not {args[0]})"
            if op in ("==", "<>"):
                py = "==" if op == "==" else "!="
                return f"({args[0]} {py} {args[1]})"
            if op in _RELATIONS:
                live = f"({args[0]} {_RELATIONS[op]} {args[1]})"
                if not frozen:
                    return live
                node = self._node("rel", op, live, f"(({args[0]}) - ({args[1]}))", expr)
                return f"R[{node.index}]"
            raise ModelicaEvalError(f"unsupported operator {op!r}")
        raise ModelicaEvalError(f"unsupported expression {type(expr).__name__}")

    def _node(self, kind, op, live, g, expr):
        key = f"{kind}|{op}|{live}"
        if key in self._node_keys:
            return self.nodes[self._node_keys[key]]
        node = _Node(len(self.nodes), kind, op, live, g, self.crefs(expr))
        self.nodes.append(node)
        self._node_keys[key] = node.index
        return node


# --------------------------------------------------------------------------
# The flat model
# --------------------------------------------------------------------------

@dataclass
class SimResult:
    """States at the segment ends (breaks and events) of a simulation."""

    t: np.ndarray
    y: np.ndarray                # shape (len(t), n_states)
    states: list[str]
    n_events: int
    n_segments: int

    def at(self, time: float, tol: float = 1e-9) -> np.ndarray:
        i = int(np.argmin(np.abs(self.t - time)))
        if abs(self.t[i] - time) > tol * max(1.0, abs(time)):
            raise KeyError(f"no stored point at t={time}")
        return self.y[i]

    def state(self, name: str) -> np.ndarray:
        return self.y[:, self.states.index(name)]


class FlatModel:
    """A flattened SpurGear model turned into an event-aware right-hand side."""

    def __init__(self, tree, class_name: str, parameters: dict | None = None,
                 start: dict | None = None):
        self.class_name = class_name
        self.tree = tree
        self.flat = flatten(tree, class_name)
        parameters = dict(parameters or {})
        start = dict(start or {})

        for eq in list(self.flat.equations) + list(self.flat.initial_equations):
            if not isinstance(eq, mast.Equation):
                raise ModelicaEvalError(f"{class_name}: unsupported {type(eq).__name__}")
        if self.flat.statements or self.flat.initial_statements:
            raise ModelicaEvalError(f"{class_name}: algorithm sections are not supported")

        syms = self.flat.symbols
        unknown = set(parameters) - set(syms)
        if unknown:
            raise ModelicaEvalError(f"unknown parameter overrides {sorted(unknown)}")

        # States: variables that appear inside der().
        probe = _Translator({}, tree)
        der_names = set()
        for eq in self.flat.equations:
            for side in (eq.left, eq.right):
                der_names |= {n for n in probe.crefs(side) if n.startswith("der(")}
        self.states = [n for n in syms if f"der({n})" in der_names]
        self.params = [n for n, s in syms.items()
                       if "parameter" in s.prefixes or "constant" in s.prefixes]
        self.algebraics = [n for n in syms if n not in self.states and n not in self.params]

        # Parameters.
        self.parameter_values = self._eval_parameters(parameters)

        # Start values of the states.
        pnames = {n: f"({v!r})" for n, v in self.parameter_values.items()}
        tr = _Translator(pnames, tree)
        self.y0 = []
        for n in self.states:
            if n in start:
                self.y0.append(float(start[n]))
                continue
            st = syms[n].start
            val = 0.0 if st is None or (isinstance(st, mast.Primary) and st.value is None) \
                else eval(tr.code(st, frozen=False), {"_m": math}, {"t": 0.0})
            self.y0.append(float(val))
        extra = set(start) - set(self.states)
        if extra:
            raise ModelicaEvalError(f"start values for non-states {sorted(extra)}")
        self.y0 = np.array(self.y0)

        self._build()

    # -- parameters ---------------------------------------------------------
    def _eval_parameters(self, overrides):
        syms = self.flat.symbols
        values: dict[str, float] = {}
        busy: set[str] = set()

        def value_of(name):
            if name in values:
                return values[name]
            if name in busy:
                raise ModelicaEvalError(f"cyclic parameter {name}")
            busy.add(name)
            if name in overrides:
                v = float(overrides[name])
            else:
                expr = syms[name].value
                if expr is None or (isinstance(expr, mast.Primary) and expr.value is None):
                    raise ModelicaEvalError(f"parameter {name} has no value")
                deps = {n for n in _Translator({}, self.tree).crefs(expr) if n in syms}
                names = {d: f"({value_of(d)!r})" for d in deps}
                code = _Translator(names, self.tree).code(expr, frozen=False)
                v = float(eval(code, {"_m": math}, {}))
            busy.discard(name)
            values[name] = v
            return v

        for n in self.params:
            value_of(n)
        return values

    # -- causalisation and code generation -----------------------------------
    def _build(self):
        states, algs = self.states, self.algebraics
        # Parameters are inlined as literals (parenthesised: a negative value
        # must stay the base of '**').
        names = {n: f"({v!r})" for n, v in self.parameter_values.items()}
        py = {}
        for i, n in enumerate(states):
            names[n] = f"y[{i}]"
        for i, n in enumerate(algs):
            names[n] = py[n] = f"a{i}"
        for i, n in enumerate(states):
            names[f"der({n})"] = py[f"der({n})"] = f"d{i}"
        tr = _Translator(names, self.tree)
        unknowns = set(py)
        self._linear = []       # (unknown, residual code) of linear solves

        eqs = []
        for eq in self.flat.equations:
            inc = {n for n in tr.crefs(eq.left) | tr.crefs(eq.right) if n in unknowns}
            eqs.append((eq, inc))
        if len(eqs) != len(unknowns):
            raise ModelicaEvalError(
                f"{self.class_name}: {len(eqs)} equations for {len(unknowns)} unknowns")

        solved: set[str] = set()
        order: list[tuple[str, str]] = []     # (unknown, python statement)
        self._solved_by = {}
        remaining = list(eqs)
        while remaining:
            progress = False
            for item in list(remaining):
                eq, inc = item
                open_ = inc - solved
                if len(open_) > 1:
                    continue
                remaining.remove(item)
                progress = True
                if not open_:
                    raise ModelicaEvalError(f"{self.class_name}: redundant equation {eq}")
                u = open_.pop()
                order.append((u, self._solve(tr, eq, u, py[u])))
                self._solved_by[u] = eq
                solved.add(u)
            if not progress:
                raise ModelicaEvalError(
                    f"{self.class_name}: algebraic loop or high-index system among "
                    f"{sorted(set().union(*(i for _, i in remaining)) - solved)}")
        self.order = order
        self.nodes = tr.nodes

        self._state_dep = self._classify(tr)

        body = "\n".join(f"    {stmt}" for _, stmt in order)
        nd = len(states)
        src = [
            "def _alg(t, y, R):",
            body if body else "    pass",
            "    return " + "(" + ", ".join([py[n] for n in algs] + [f"d{i}" for i in range(nd)]) + ",)",
            "",
            "def rhs(t, y, R):",
            body if body else "    pass",
            "    return [" + ", ".join(f"d{i}" for i in range(nd)) + "]",
            "",
            "def live(t, y, R):",
            body if body else "    pass",
            "    return [" + ", ".join(n.live for n in self.nodes) + "]",
            "",
        ]
        for n in self.nodes:
            if n.kind == "rel":
                src += [f"def g{n.index}(t, y, R):", body if body else "    pass",
                        f"    return {n.g}", ""]
        self.source = "\n".join(src)
        ns = {"_m": math}
        exec(compile(self.source, f"<{self.class_name}>", "exec"), ns)
        self._alg = ns["_alg"]
        self._rhs = ns["rhs"]
        self._live = ns["live"]
        self._g = {n.index: ns[f"g{n.index}"] for n in self.nodes if n.kind == "rel"}
        self._check_linear_solves()

    def _solve(self, tr, eq, u, pyname):
        """Python statement solving ``eq`` for unknown ``u``."""
        for side, other in ((eq.left, eq.right), (eq.right, eq.left)):
            if u.startswith("der("):
                direct = (isinstance(side, mast.Expression) and side.operator == "der"
                          and "der(" + cref_name(side.operands[0]) + ")" == u)
            else:
                direct = isinstance(side, mast.ComponentRef) and cref_name(side) == u
            if direct and u not in tr.crefs(other):
                return f"{pyname} = {tr.code(other)}"
        # Linear in u: residual r(u) = r0 + u*(r1 - r0).
        saved = tr.names[u]
        tr.names[u] = "_u"
        res = f"(({tr.code(eq.left)}) - ({tr.code(eq.right)}))"
        tr.names[u] = saved
        self._linear.append((u, res))
        return f"_u = 0.0; _r0 = {res}; _u = 1.0; _r1 = {res}; {pyname} = _r0/(_r0 - _r1)"

    def _check_linear_solves(self):
        if not self._linear:
            return
        # Probe the residuals at u = 2 with the other values of a live evaluation.
        R = self._live(0.0, self.y0, [0.0] * len(self.nodes)) if self.nodes else []
        R = self._live(0.0, self.y0, R) if self.nodes else []
        vals = self._alg(0.0, self.y0, R)
        env = {"_m": math, "t": 0.0, "y": self.y0, "R": R}
        keys = [f"a{i}" for i in range(len(self.algebraics))] + \
               [f"d{i}" for i in range(len(self.states))]
        env.update(dict(zip(keys, vals)))
        for u, res in self._linear:
            r = [eval(res, env, {"_u": x}) for x in (0.0, 1.0, 2.0)]
            scale = max(abs(x) for x in r) or 1.0
            if abs(r[2] - 2 * r[1] + r[0]) > 1e-9 * scale:
                raise ModelicaEvalError(f"equation for {u} is not linear in {u}")

    def _classify(self, tr):
        """For each event node: does it depend on the states?"""
        states = set(self.states)
        dep: dict[str, bool] = {}
        solved_by = self._solved_by

        def depends(name, seen=()):
            if name in dep:
                return dep[name]
            if name in states:
                return True
            if name.startswith("der("):
                return True
            eq = solved_by.get(name)
            if eq is None:
                return False            # parameter, constant or time
            if name in seen:
                return True
            names = tr.crefs(eq.left) | tr.crefs(eq.right)
            d = any(depends(n, seen + (name,)) for n in names if n != name)
            dep[name] = d
            return d

        return [any(depends(n) for n in node.crefs) for node in self.nodes]

    # -- evaluation ------------------------------------------------------------
    def variables(self, t: float, y, R) -> dict[str, float]:
        vals = self._alg(t, y, R)
        out = dict(zip(self.states, map(float, y)))
        out.update(dict(zip(self.algebraics, map(float, vals[:len(self.algebraics)]))))
        for n, d in zip(self.states, vals[len(self.algebraics):]):
            out[f"der({n})"] = float(d)
        return out

    def _modes(self, t0, t1, y0, R):
        """Frozen values for the segment [t0, t1) starting at state y0."""
        if not self.nodes:
            return []
        R = list(R)
        h = 1e-7 * (t1 - t0)
        tm = 0.5 * (t0 + t1)
        for _ in range(10):
            yd = np.asarray(self._rhs(t0, y0, R))
            yp = y0 + h * yd
            live_state = self._live(t0 + h, yp, R)
            live_time = self._live(tm, y0, R)
            new = [float(ls) if sd else float(lt)
                   for ls, lt, sd in zip(live_state, live_time, self._state_dep)]
            if new == R:
                return R
            R = new
        raise ModelicaEvalError("event iteration did not converge")

    def simulate(self, t_end: float, breaks=(), rtol=1e-12, atol=1e-12,
                 y0=None, t0=0.0, max_events=100000) -> SimResult:
        """Integrate from t0 to t_end, restarting at every break and event."""
        y = np.array(self.y0 if y0 is None else y0, dtype=float)
        t = float(t0)
        grid = sorted({float(b) for b in breaks if t0 < b < t_end} | {float(t_end)})
        ts, ys = [t], [y.copy()]
        n_events = n_segments = 0
        # Initial frozen values: a live evaluation at the start point.
        R = [0.0] * len(self.nodes)
        for _ in range(3):
            R = [float(v) for v in self._live(t, y, R)] if self.nodes else []
        gi = 0
        while gi < len(grid):
            t1 = grid[gi]
            R = self._modes(t, t1, y, R)
            events = []
            for node, sd in zip(self.nodes, self._state_dep):
                if node.kind == "rel" and sd:
                    events.append(self._event_function(node, R))
            sol = solve_ivp(self._rhs, (t, t1), y, method="DOP853", rtol=rtol, atol=atol,
                            events=events or None, args=(R,))
            if sol.status < 0:
                raise RuntimeError(sol.message)
            n_segments += 1
            if sol.status == 1:
                te = min(float(ev[0]) for ev in sol.t_events if len(ev))
                k = next(i for i, ev in enumerate(sol.t_events) if len(ev) and ev[0] == te)
                y = np.array(sol.y_events[k][0])
                # Check that the time-only discontinuities did not move inside.
                self._check_time_nodes(t, te, y, R)
                t = te
                n_events += 1
                if n_events > max_events:
                    raise RuntimeError("too many events")
                ts.append(t)
                ys.append(y.copy())
                continue
            y = sol.y[:, -1].copy()
            self._check_time_nodes(t, t1, y, R)
            t = t1
            ts.append(t)
            ys.append(y.copy())
            gi += 1
        return SimResult(np.array(ts), np.array(ys), list(self.states), n_events, n_segments)

    def _event_function(self, node, R):
        g = self._g[node.index]
        frozen = bool(R[node.index])
        op = node.op
        # The relation is true for g > 0 ('>', '>=') or g < 0 ('<', '<=').
        positive_when_true = op in (">", ">=")
        # An event is a crossing that would make the relation leave its value.
        if frozen == positive_when_true:
            direction = -1.0
        else:
            direction = 1.0

        def ev(t, y, R):
            return g(t, y, R)

        ev.terminal = True
        ev.direction = direction
        return ev

    def _check_time_nodes(self, ta, tb, yb, R):
        if not any(not sd for sd in self._state_dep):
            return
        h = 1e-7 * (tb - ta)
        for tt in (ta + h, tb - h):
            live = self._live(tt, yb, R)
            for i, sd in enumerate(self._state_dep):
                if not sd and float(live[i]) != R[i]:
                    raise ModelicaEvalError(
                        f"time-only discontinuity {i} changes inside [{ta}, {tb}]: "
                        "a break is missing")
