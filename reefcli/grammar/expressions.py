"""Expressions compiled to Python closures over a scope (a dict of name -> value).

Random functions draw from the individual's generator, passed in the scope as ``__rng__``:
the only source of randomness a grammar has.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable

from reefcli.grammar import ast
from reefcli.grammar.errors import located

Scope = dict
Compiled = Callable[[Scope], object]

LARGEST = 1e12  # |value| of any number an expression computes: no shape needs more


def _ranged(fn):
    """An arithmetic operator whose result must be a finite number within LARGEST: an
    expression that overflows, or gives NaN, is an error where it is written."""

    def apply(a, b):
        if not (isinstance(a, int | float) and isinstance(b, int | float)):
            # "ab" * 10**9 would build a gigabyte of text
            raise TypeError(f"expected numbers (got {a!r:.40} and {b!r:.40})")
        value = fn(a, b)
        if type(value) in (int, float) and not -LARGEST <= value <= LARGEST:
            raise OverflowError(f"result {value:.3g} is out of range (|x| <= {LARGEST:g})")
        return value

    return apply


def _power(a, b):
    # 9**9**9 is an exact integer of 370 million digits: refuse it before Python computes it
    if (isinstance(a, int | float) and isinstance(b, int | float) and abs(a) > 1
            and b * math.log10(abs(a)) > math.log10(LARGEST)):
        raise OverflowError(f"{a:g} ** {b:g} is out of range (|x| <= {LARGEST:g})")
    if a < 0 and not float(b).is_integer():
        raise ValueError(f"a negative number to a fractional power ({a:g} ** {b:g})")
    return a ** b


_BINARY = {"+": _ranged(operator.add), "-": _ranged(operator.sub),
           "*": _ranged(operator.mul), "/": _ranged(operator.truediv),
           "%": _ranged(operator.mod), "**": _ranged(_power), "<": operator.lt,
           "<=": operator.le, ">": operator.gt, ">=": operator.ge, "==": operator.eq,
           "!=": operator.ne}


def _rng(scope):
    return scope["__rng__"]


# name -> (function(scope, *args), min args, max args); the registry of built-in functions
FUNCTIONS: dict[str, tuple[Callable, int, int]] = {
    # a + (b - a) u and m + sd z are what Generator.uniform and .normal compute, bit for bit,
    # without their argument handling (a grammar draws dozens of times per individual)
    "uniform": (lambda s, a=0.0, b=1.0: float(a + (b - a) * _rng(s).random()), 0, 2),
    "normal": (lambda s, m=0.0, sd=1.0: float(m + sd * _rng(s).standard_normal()), 0, 2),
    "chance": (lambda s, p: bool(_rng(s).random() < p), 1, 1),
    "integer": (lambda s, lo, hi: int(_rng(s).integers(int(lo), int(hi) + 1)), 2, 2),
    "sin": (lambda s, x: math.sin(math.radians(x)), 1, 1),
    "cos": (lambda s, x: math.cos(math.radians(x)), 1, 1),
    "sqrt": (lambda s, x: math.sqrt(x), 1, 1),
    "abs": (lambda s, x: abs(x), 1, 1),
    "min": (lambda s, *xs: min(xs), 1, 8),
    "max": (lambda s, *xs: max(xs), 1, 8),
    "clamp": (lambda s, x, lo, hi: min(max(x, lo), hi), 3, 3),
    "lerp": (lambda s, a, b, t: a + (b - a) * t, 3, 3),
    "floor": (lambda s, x: math.floor(x), 1, 1),
    "round": (lambda s, x: round(x), 1, 1),
    "exp": (lambda s, x: math.exp(x), 1, 1),
    "log": (lambda s, x: math.log(x), 1, 1),
}
CONSTANTS = {"pi": math.pi, "golden_angle": 137.50776405003785, "true": True, "false": False}


def constant(value) -> Compiled:
    """A compiled expression that is a constant: operators fold it in, the expander reads
    ``value`` without a call."""

    def const(s):
        return value

    const.value = value
    return const


def is_constant(compiled) -> bool:
    return hasattr(compiled, "value")


class Compiler:
    """Compiles expressions of one program; errors name the program's file and position."""

    def __init__(self, program: ast.Program):
        self.program = program

    def error(self, pos: ast.Pos, message: str):
        return located(self.program.path, self.program.source, pos.line, pos.column, message)

    def compile(self, expr: ast.Expr) -> Compiled:
        if isinstance(expr, ast.Num):
            return constant(int(expr.value) if expr.value.is_integer() else expr.value)
        if isinstance(expr, ast.Str):
            return constant(expr.value)
        if isinstance(expr, ast.Var):
            return self._var(expr)
        if isinstance(expr, ast.Unary):
            inner = self.compile(expr.operand)
            if is_constant(inner) and isinstance(inner.value, int | float):
                return constant(-inner.value if expr.op == "neg" else not inner.value)
            if expr.op != "neg":
                return lambda s: not inner(s)
            pos = expr.pos

            def negate(s):
                value = inner(s)
                if isinstance(value, bool) or not isinstance(value, int | float):
                    raise self.error(pos, f"cannot negate {value!r:.40}: expected a number")
                return -value

            return negate
        if isinstance(expr, ast.BinOp):
            return self._binary(expr)
        if isinstance(expr, ast.Func):
            return self._func(expr)
        if isinstance(expr, ast.List):
            items = [self.compile(i) for i in expr.items]
            return lambda s: [i(s) for i in items]
        raise TypeError(expr)

    def _var(self, expr: ast.Var) -> Compiled:
        name = expr.name
        if name in CONSTANTS:
            return constant(CONSTANTS[name])

        def look(s):
            try:
                return s[name]
            except KeyError:
                known = sorted(k for k in s if not k.startswith("__"))
                from reefcli.grammar.parser import suggest

                raise self.error(expr.pos, f"unknown name {name!r}{suggest(name, known)}") \
                    from None

        look.name = name  # lets an operator read the scope directly
        return look

    def _binary(self, expr: ast.BinOp) -> Compiled:
        left, right = self.compile(expr.left), self.compile(expr.right)
        if expr.op == "and":
            return lambda s: left(s) and right(s)
        if expr.op == "or":
            return lambda s: left(s) or right(s)
        fn = _BINARY[expr.op]
        pos = expr.pos

        def failed(exc):
            if isinstance(exc, ZeroDivisionError):
                return self.error(pos, "division by zero")
            return self.error(pos, f"cannot compute {expr.op!r}: {exc}")

        errors = (ZeroDivisionError, TypeError, OverflowError, ValueError)
        if is_constant(left) and is_constant(right):
            try:  # folded once; an operation that fails is left to fail where it runs
                return constant(fn(left.value, right.value))
            except errors:
                pass
        # Operands that are names or constants are read directly: expressions run for
        # every module of every individual, and each closure call costs.
        lname, rname = getattr(left, "name", None), getattr(right, "name", None)
        if lname is not None and is_constant(right):
            value = right.value

            def apply(s):
                try:
                    return fn(s[lname], value)
                except KeyError:
                    left(s)  # raises the unknown-name error
                    raise
                except errors as exc:
                    raise failed(exc) from None
        elif lname is not None and rname is not None:
            def apply(s):
                try:
                    return fn(s[lname], s[rname])
                except KeyError:
                    left(s)
                    right(s)
                    raise
                except errors as exc:
                    raise failed(exc) from None
        elif is_constant(left):
            value = left.value

            def apply(s):
                try:
                    return fn(value, right(s))
                except errors as exc:
                    raise failed(exc) from None
        elif is_constant(right):
            value = right.value

            def apply(s):
                try:
                    return fn(left(s), value)
                except errors as exc:
                    raise failed(exc) from None
        else:
            def apply(s):
                try:
                    return fn(left(s), right(s))
                except errors as exc:
                    raise failed(exc) from None

        return apply

    def _func(self, expr: ast.Func) -> Compiled:
        from reefcli.grammar.parser import suggest

        if expr.name not in FUNCTIONS:
            raise self.error(expr.pos, f"unknown function {expr.name!r}"
                                       f"{suggest(expr.name, FUNCTIONS)}")
        fn, lo, hi = FUNCTIONS[expr.name]
        if any(a.name is not None for a in expr.args):
            raise self.error(expr.pos, f"{expr.name}() takes positional arguments only")
        if not lo <= len(expr.args) <= hi:
            raise self.error(expr.pos, f"{expr.name}() takes {lo}-{hi} arguments, "
                                       f"got {len(expr.args)}")
        args = [self.compile(a.value) for a in expr.args]
        pos = expr.pos
        errors = (TypeError, ValueError, OverflowError)
        if len(args) == 1:
            (first,) = args

            def call(s):
                try:
                    return fn(s, first(s))
                except errors as exc:
                    raise self.error(pos, f"{expr.name}(): {exc}") from None
        elif len(args) == 2:
            first, second = args

            def call(s):
                try:
                    return fn(s, first(s), second(s))
                except errors as exc:
                    raise self.error(pos, f"{expr.name}(): {exc}") from None
        else:
            def call(s):
                try:
                    return fn(s, *[a(s) for a in args])
                except errors as exc:
                    raise self.error(pos, f"{expr.name}(): {exc}") from None

        return call
