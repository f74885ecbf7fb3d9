"""Loading a grammar (parse + static checks) and expanding it for one individual.

Expansion is a parametric, stochastic L-system: starting from the axiom, every module that
names a rule is rewritten, in parallel, by the first rule whose arity matches and whose
condition holds, choosing among its weighted alternatives with the individual's generator.
It stops when only operations remain; exceeding the depth or element budget is an error.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from reefcli.grammar import ast
from reefcli.grammar.errors import GrammarError, located
from reefcli.grammar.expressions import Compiler, constant, is_constant
from reefcli.grammar.operations import OPERATIONS
from reefcli.grammar.parser import is_turtle, parse, suggest

DEFAULT_BUDGET = {"depth": 16, "elements": 20000, "triangles": 2000}
# The most a grammar may raise its budgets to: an individual is a base mesh of thousands of
# triangles, not millions (the GPU adds the detail).
BUDGET_LIMITS = {"depth": 64, "elements": 1_000_000, "triangles": 200_000}
INDIVIDUAL = ("radius", "vigor", "age", "seed")
PUSH, POP = "[", "]"


@dataclass(slots=True)  # not frozen: words hold thousands of these, built per individual
class Module:
    symbol: str
    args: dict  # operation arguments by name (rules: their formals by name)
    label: str | None
    pos: ast.Pos


class _CompiledCall:
    """A call site: its arguments as (name, compiled expression or None, constant)."""

    __slots__ = ("args", "call", "kind")

    def __init__(self, call, kind, values, names):
        self.call, self.kind = call, kind
        self.args = [(n, None, v.value) if is_constant(v) else (n, v, None)
                     for n, v in zip(names, values, strict=True)]


class Grammar:
    """A checked, compiled grammar file."""

    def __init__(self, program: ast.Program):
        self.program = program
        self.name = program.name
        self.compiler = Compiler(program)
        self.params = [(p.name, self.compiler.compile(p.default), p.pos) for p in program.params]
        self.budget = {k: self.compiler.compile(v) for k, v in program.budget.items()}
        for key, pos in program.budget_pos.items():
            if key not in DEFAULT_BUDGET:
                raise self._error(pos, f"unknown budget {key!r} (expected "
                                       f"{', '.join(DEFAULT_BUDGET)})")
        self.rules: dict[str, list] = {}
        for name, rules in program.rules.items():
            if name in OPERATIONS or is_turtle(name):
                raise self._error(rules[0].pos, f"rule {name!r} has the name of an operation")
            self.rules[name] = [
                (r, (self.compiler.compile(r.condition) if r.condition is not None else None),
                 [((self.compiler.compile(a.weight) if a.weight is not None else None),
                   self._word(a.word)) for a in r.alternatives])
                for r in rules]
        self.axiom = self._word(program.axiom)

    def _error(self, pos: ast.Pos, message: str) -> GrammarError:
        return located(self.program.path, self.program.source, pos.line, pos.column, message)

    # -- static checks and compilation of words ---------------------------------------------
    def _word(self, word) -> list:
        out = []
        for el in word:
            if isinstance(el, ast.Branch):
                out.append(("branch", self._word(el.word)))
            elif isinstance(el, ast.Repeat):
                out.append(("repeat", el.var, self.compiler.compile(el.count), self._word(el.word),
                            el.pos))
            else:
                out.append(("call", self._call(el)))
        return out

    def _call(self, call: ast.Call) -> _CompiledCall:
        sym = call.symbol
        if sym in self.program.rules:
            if any(a.name is not None for a in call.args):
                raise self._error(call.pos, f"rule {sym!r} takes positional arguments only")
            arities = {len(r.formals) for r in self.program.rules[sym]}
            if len(call.args) not in arities:
                raise self._error(call.pos, f"{sym} is called with {len(call.args)} "
                                            f"argument(s); its rules take "
                                            f"{' or '.join(map(str, sorted(arities)))}")
            if call.label is not None:
                raise self._error(call.pos, "only operations can be labelled")
            # the formals of the first rule with this arity name the values
            formals = next(r.formals for r in self.program.rules[sym]
                           if len(r.formals) == len(call.args))
            return _CompiledCall(call, "rule", [self.compiler.compile(a.value)
                                                for a in call.args], formals)
        op_name = _turtle_op(sym) if is_turtle(sym) else sym
        spec = OPERATIONS.get(op_name)
        if spec is None:
            known = list(OPERATIONS) + list(self.program.rules)
            raise self._error(call.pos, f"unknown operation {sym!r}{suggest(sym, known)}")
        positional, keywords = [], {}
        for k, a in enumerate(call.args):
            slot = a.name if a.name is not None else (spec.params[k] if k < len(spec.params)
                                                      else None)
            if slot in spec.labels and isinstance(a.value, ast.Var):
                compiled = constant(a.value.name)
            else:
                compiled = self.compiler.compile(a.value)
            if a.name is None:
                if keywords:
                    raise self._error(call.pos, "positional argument after a named one")
                positional.append(compiled)
            else:
                keywords[a.name] = compiled
        bound, problem = spec.bind(positional, keywords)
        if problem:
            raise self._error(call.pos, problem)
        names = list(bound)
        values = [bound[n] if callable(bound[n]) else constant(bound[n]) for n in names]
        return _CompiledCall(call, op_name, values, names)

    # -- binding and expansion ----------------------------------------------------------------
    def param_names(self) -> list[str]:
        return [name for name, _c, _p in self.params]

    def scope(self, individual: dict, overrides: dict | None = None,
              rng: np.random.Generator | None = None) -> dict:
        """Parameter values for one individual: defaults evaluated in order, with the
        species file's values (``overrides``: constants, or compiled expressions evaluated
        on the scope so far) taking their place."""
        overrides = overrides or {}
        scope = {"__rng__": rng if rng is not None else np.random.default_rng(0)}
        for key in INDIVIDUAL:
            scope[key] = individual.get(key, {"radius": 1.0, "vigor": 1.0}.get(key, 0))
        for name, compiled, _pos in self.params:
            if name in overrides:
                value = overrides[name]
                scope[name] = value(scope) if callable(value) else value
            else:
                scope[name] = compiled(scope)
        return scope

    def budgets(self, scope: dict) -> dict:
        out = dict(DEFAULT_BUDGET)
        for key, value in self.budget.items():
            got = value(scope)
            if (isinstance(got, bool) or not isinstance(got, int | float)
                    or not 0 < got <= BUDGET_LIMITS[key]):
                raise self._error(self.program.budget_pos[key],
                                  f"budget {key} must be a number in 1..{BUDGET_LIMITS[key]:,}"
                                  f" (got {got!r:.60})")
            out[key] = int(got)
        return out

    def expand(self, scope: dict) -> list:
        """The final word: Modules of operations and PUSH/POP markers."""
        budget = self.budgets(scope)
        scope = {**scope, "__elements__": budget["elements"]}
        word = self._instantiate(self.axiom, scope)
        for depth in range(budget["depth"] + 1):
            pending = next((t for t in word if isinstance(t, Module) and t.symbol in self.rules),
                           None)
            if pending is None:
                return word
            if depth == budget["depth"]:
                raise self._error(pending.pos, f"expansion exceeds the depth budget of "
                                               f"{budget['depth']} rewrites ({pending.symbol!r} "
                                               f"is still unexpanded)")
            new = []
            for t in word:
                if isinstance(t, Module) and t.symbol in self.rules:
                    new.extend(self._rewrite(t, scope))
                else:
                    new.append(t)
                if len(new) > budget["elements"]:
                    raise self._error(t.pos if isinstance(t, Module) else ast.Pos(0, 0),
                                      f"expansion exceeds the element budget of "
                                      f"{budget['elements']} elements")
            word = new
        return word

    def _rewrite(self, module: Module, scope: dict) -> list:
        values = module.args
        for rule, condition, alternatives in self.rules[module.symbol]:
            if len(rule.formals) != len(values):
                continue
            local = dict(scope)
            local.update(values)
            if condition is not None and not condition(local):
                continue
            if len(alternatives) == 1:
                chosen = alternatives[0][1]
            else:
                weights = np.array([float(w(local)) if w is not None else 1.0
                                    for w, _word in alternatives])
                if np.any(weights < 0) or weights.sum() <= 0:
                    raise self._error(rule.pos, f"weights of {rule.name!r} must be >= 0 with "
                                                f"a positive sum (got {weights.tolist()})")
                pick = float(scope["__rng__"].random()) * weights.sum()
                chosen = alternatives[int(np.searchsorted(np.cumsum(weights), pick,
                                                          side="right"))
                                      if pick < weights.sum() else -1][1]
            return self._instantiate(chosen, local)
        shown = ", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in values.values())
        raise self._error(module.pos, f"no rule for {module.symbol}({shown}) applies "
                                      f"(add a rule without a condition as a fallback)")

    def _instantiate(self, word: list, scope: dict) -> list:
        out: list = []
        for item in word:
            kind = item[0]
            if kind == "branch":
                out.append(PUSH)
                out.extend(self._instantiate(item[1], scope))
                out.append(POP)
            elif kind == "repeat":
                _k, var, count, inner, pos = item
                n = count(scope)
                if (isinstance(n, bool) or not isinstance(n, int | float)
                        or not float(n).is_integer() or n < 0):
                    raise self._error(pos, f"repeat count must be a whole number >= 0 "
                                           f"(got {n!r:.60})")
                limit = scope.get("__elements__", DEFAULT_BUDGET["elements"])
                if n > limit:
                    raise self._error(pos, f"repeat count {n:g} exceeds the element budget "
                                           f"of {limit} elements")
                for i in range(int(n)):
                    local = dict(scope)
                    local[var] = i
                    out.extend(self._instantiate(inner, local))
                    if len(out) > limit:
                        raise self._error(pos, f"expansion exceeds the element budget of "
                                               f"{limit} elements")
            else:
                cc = item[1]
                args = {n: value if f is None else f(scope) for n, f, value in cc.args}
                if cc.kind == "rule":
                    out.append(Module(cc.call.symbol, args, None, cc.call.pos))
                else:
                    out.append(Module(cc.kind, args, cc.call.label, cc.call.pos))
        return out


def _turtle_op(symbol: str) -> str:
    return {"+": "yaw_left", "-": "yaw_right", "&": "pitch_down", "^": "pitch_up",
            "\\": "roll_left", "/": "roll_right"}[symbol]


def load_grammar(path: str | Path, display: str | None = None) -> Grammar:
    path = Path(path)
    try:
        source = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise GrammarError(f"{path}: no such grammar file") from None
    program = parse(source, display or str(path))
    if program.name != path.stem:
        raise GrammarError(f"{display or path}:1: grammar is named {program.name!r}; it must "
                           f"match the file name {path.stem!r}")
    return Grammar(program)
