"""Physical dimensions: of the variables of every domain, of the parameters of
every element kind and two-port, and of expressions built from them.

A :class:`Dim` is a vector of rational exponents over the SI base
dimensions mass, length, time, current and temperature (M, L, T, I, Θ).
The radian is dimensionless, as in SI (and in pint): a torsional spring's
N·m/rad is N·m, a rack's radius m/rad is m, a motor constant V·s/rad is
V·s (= N·m/A). Every angle is in radians, so this is consistent.

A :class:`Dimensions` gives the dimension of an expression, term by term
(:mod:`symdyn.model.roles` finds the dimension of each parameter of a
problem from its role).

>>> str(Dim(M=1, T=-1))
'N·s/m'
>>> str(KIND_DIMENSIONS["inductor"])
'H'
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import sympy

from .domains import KINDS, Role
from .elements import Source, TwoPort

__all__ = ["Dim", "DIMENSIONLESS", "UNKNOWN", "BASE", "SECOND", "domain_dimensions",
           "KIND_DIMENSIONS", "source_dimension", "two_port_dimensions", "variable_dimensions",
           "expression_dimension", "Dimensions", "DimensionMismatch", "readable", "sample_terms"]

#: The SI base dimensions symdyn uses, in this order.
BASE = ("M", "L", "T", "I", "K")
_PINT_BASE = {"[mass]": "M", "[length]": "L", "[time]": "T", "[current]": "I",
              "[temperature]": "K"}


@dataclass(frozen=True)
class Dim:
    """A dimension: rational exponents of M, L, T, I, Θ (written K)."""

    exps: tuple = (0, 0, 0, 0, 0)

    def __init__(self, exps=None, **kw):
        e = list(exps or (0,) * len(BASE))
        for k, v in kw.items():
            e[BASE.index(k)] = v
        object.__setattr__(self, "exps", tuple(_exponent(x) for x in e))

    @classmethod
    def from_pint(cls, dimensionality):
        """From a pint dimensionality; None for a base dimension symdyn has
        no use for (amount of substance, luminous intensity)."""
        kw = {}
        for k, v in dict(dimensionality).items():
            if k not in _PINT_BASE:
                return None
            kw[_PINT_BASE[k]] = v
        return cls(**kw)

    def __mul__(self, other):
        return Dim(tuple(a + b for a, b in zip(self.exps, other.exps)))

    def __truediv__(self, other):
        return Dim(tuple(a - b for a, b in zip(self.exps, other.exps)))

    def __pow__(self, k):
        k = _exponent(k)
        return Dim(tuple(a * k for a in self.exps))

    def scaled_sum(self, terms):
        """``self * prod(d ** e for d, e in terms)``, in one step (for many monomials)."""
        out = list(self.exps)
        for d, e in terms:
            for i, x in enumerate(d.exps):
                if x:
                    out[i] += x * e
        return Dim(out)

    @property
    def dimensionless(self):
        return not any(self.exps)

    def __str__(self):
        return readable(self)

    def __repr__(self):
        return f"Dim({readable(self)})"


def _exponent(x):
    """An exponent as an int when it is whole, else a Fraction."""
    if isinstance(x, int):
        return x
    f = Fraction(x)
    return f.numerator if f.denominator == 1 else f


DIMENSIONLESS = Dim()
#: Marks "not known": a number that stands for a parameter, a parameter in no role.
UNKNOWN = None

_KG, _M, _S, _A, _K = (Dim(**{b: 1}) for b in BASE)  # noqa: E741
_N = _KG * _M / _S ** 2
_V = _KG * _M ** 2 / (_S ** 3 * _A)
_PA = _N / _M ** 2
_W = _N * _M / _S

#: Named SI dimensions as they are printed, preferred in this order for a match.
_NAMED = [
    ("1", DIMENSIONLESS), ("kg", _KG), ("m", _M), ("s", _S), ("A", _A), ("K", _K),
    ("N", _N), ("N·m", _N * _M), ("W", _W), ("Pa", _PA), ("V", _V), ("Ω", _V / _A),
    ("F", _A * _S / _V), ("H", _V * _S / _A), ("C", _A * _S),
    ("m/s", _M / _S), ("m/s²", _M / _S ** 2), ("1/s", _S ** -1), ("1/s²", _S ** -2),
    ("N/m", _N / _M), ("N·s/m", _N * _S / _M), ("N·s", _N * _S), ("kg·m²", _KG * _M ** 2),
    ("N·m·s", _N * _M * _S), ("m³/s", _M ** 3 / _S), ("m³", _M ** 3), ("m²", _M ** 2),
    ("m³/Pa", _M ** 3 / _PA), ("Pa·s/m³", _PA * _S / _M ** 3),
    ("Pa·s²/m³", _PA * _S ** 2 / _M ** 3), ("J/K", _W * _S / _K), ("K/W", _K / _W),
    ("V·s", _V * _S), ("N·m/A", _N * _M / _A), ("V/A", _V / _A),
]
_BY_DIM = {}
for _name, _d in _NAMED:
    _BY_DIM.setdefault(_d, _name)
#: Units a readable form may start from, before base units finish it.
_LEADS = [("N", _N), ("N·m", _N * _M), ("Pa", _PA), ("V", _V), ("W", _W), ("A", _A),
          ("kg", _KG), ("Ω", _V / _A), ("F", _A * _S / _V), ("H", _V * _S / _A)]
_BASE_WORDS = ("kg", "m", "s", "A", "K")
_SUPER = str.maketrans("0123456789-/", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻ᐟ")


def _power(word, k):
    if k == 1:
        return word
    return word + str(k).translate(_SUPER)


def _from_base(d, lead=None):
    num = [lead] if lead else []
    den = []
    for word, k in zip(_BASE_WORDS, d.exps):
        if k > 0:
            num.append(_power(word, k))
        elif k < 0:
            den.append(_power(word, -k))
    top = "·".join(num) or "1"
    if not den:
        return top
    return top + "/" + ("·".join(den) if len(den) == 1 else "(" + "·".join(den) + ")")


def readable(d):
    """A dimension in readable SI: ``N·s/m``, ``kg·m²``, ``V``, ``1`` for none."""
    if d is None:
        return "?"
    if d in _BY_DIM:
        return _BY_DIM[d]

    def cost(rest, lead):
        return sum(abs(x) for x in rest.exps) + (1 if lead else 0)
    best = (cost(d, None), _from_base(d))
    for word, u in _LEADS:
        for k in (1, 2, -1):
            rest = d / u ** k
            c = cost(rest, word) + (abs(k) - 1)
            if c < best[0]:
                lead = _power(word, k) if k > 0 else None
                text = _from_base(rest, lead) if k > 0 else None
                if text:
                    best = (c, text)
    return best[1]


# --- the dimensions of the variables -------------------------------------------------

def domain_dimensions(domain):
    """``(through, across, displacement)`` dimensions of a domain (displacement None
    for a domain without one)."""
    name = domain.name if hasattr(domain, "name") else domain
    return _DOMAIN_DIMS[name]


_DOMAIN_DIMS = {
    "translational": (_N, _M / _S, _M),
    "rotational": (_N * _M, _S ** -1, DIMENSIONLESS),
    "electrical": (_A, _V, None),
    "fluid": (_M ** 3 / _S, _PA, None),
    "thermal": (_W, _K, None),
}


def _law_dimension(kind):
    """The parameter's dimension from its law ``alpha f = beta v`` (DESIGN §1)."""
    f, v, _ = domain_dimensions(kind.domain)
    law = kind.law
    # parameter on the across side: f [/T if d on f] = p v [/T if d on v]
    ds = {"through": 0, "across": 0}
    if law.derivative_on:
        ds[law.derivative_on] = 1
    ft, vt = f / _S ** ds["through"], v / _S ** ds["across"]
    return ft / vt if law.parameter_on == "across" else vt / ft


#: The dimension of the value of every passive kind, from its law.
KIND_DIMENSIONS = {name: _law_dimension(k) for name, k in KINDS.items() if k.law is not None}


def source_dimension(kind):
    """What a source of this kind delivers: its domain's through or across variable."""
    f, v, _ = domain_dimensions(kind.domain)
    return f if kind.role == Role.THROUGH_SOURCE else v


def two_port_dimensions(kind, domains):
    """``{key: dimension}`` of a named two-port's keys and of its ``modulus``,
    from its law and the domains of its ports (transformer n = v2/v1, gyrator
    r = v2/f1)."""
    (f1, v1, _), (f2, v2, _) = (domain_dimensions(d) for d in domains)
    transformer, gyrator = v2 / v1, v2 / f1
    length = _M
    table = {
        "transformer": {"modulus": transformer},
        "gyrator": {"modulus": gyrator},
        "lever": {"l1": length, "l2": length, "modulus": DIMENSIONLESS},
        "gear_pair": {"n1": DIMENSIONLESS, "n2": DIMENSIONLESS, "r1": length, "r2": length,
                      "modulus": DIMENSIONLESS},
        "belt": {"r1": length, "r2": length, "modulus": DIMENSIONLESS},
        "rack_pinion": {"radius": transformer, "modulus": transformer},     # m (/rad)
        "piston": {"area": gyrator ** -1, "modulus": gyrator},              # m²
        "dc_motor": {"constant": transformer ** -1, "modulus": transformer},  # V·s = N·m/A
        "electrical_transformer": {"n1": DIMENSIONLESS, "n2": DIMENSIONLESS,
                                   "ratio": DIMENSIONLESS, "modulus": DIMENSIONLESS},
    }
    return table[kind]


def variable_dimensions(problem):
    """``{name: Dim}`` of every variable of the problem: each element's through
    and across variable (``F_M``, ``v_M``), displacements (``x_M``,
    ``theta_J``), two-ports' port variables and each source's input (by the
    source's name)."""
    out = {}
    for el in problem.elements:
        if isinstance(el, TwoPort):
            for k, d in ((1, el.domains and el.domains[0]), (2, el.domains and el.domains[1])):
                if d is None:
                    continue
                f, v, _ = domain_dimensions(d)
                ft, vt = el.port_variables(k)
                out[ft], out[vt] = f, v
            continue
        f, v, x = domain_dimensions(el.domain)
        out[el.through], out[el.across] = f, v
        if el.domain.displacement:
            out[f"{el.domain.displacement}_{el.name}"] = x
        if isinstance(el, Source):
            out[el.name] = source_dimension(el.info)
    return out


# --- the dimension of an expression ----------------------------------------------------

#: An Add of more terms than this is judged on a sample of them (first, last, spread).
MAX_SAMPLED_TERMS = 24
_DIMENSIONLESS_FUNCTIONS = (sympy.exp, sympy.sin, sympy.cos, sympy.tan, sympy.log, sympy.sinh,
                            sympy.cosh, sympy.tanh, sympy.atan, sympy.asin, sympy.acos)
#: The dimension of time.
SECOND = _TIME_DIM = _S


class DimensionMismatch(ValueError):
    """Terms of one sum (or the two sides of an equation) of different dimensions:
    ``expr`` the sum, ``terms`` a list of ``(term, Dim)``."""

    def __init__(self, expr, terms, what="sum"):
        self.expr, self.terms, self.what = expr, terms, what
        shown = "; ".join(f"{term} has {readable(d)}" for term, d in terms)
        super().__init__(f"dimensions differ in the {what} {expr}: {shown}")


def sample_terms(args, limit=MAX_SAMPLED_TERMS):
    """At most ``limit`` of ``args``: the first and last ones and an even spread."""
    n = len(args)
    if n <= limit:
        return list(args)
    head = limit // 2
    rest = limit - head
    step = (n - head) / rest
    return list(args[:head]) + [args[head + int(i * step)] for i in range(rest)]


class Dimensions:
    """The dimensions of a problem's symbols and variables.

    ``symbols`` maps sympy symbols to :class:`Dim`; ``variables`` maps the
    names of functions of t (``v_M``, ``F_K``, a source's input by its name)
    to theirs; ``numbers`` says whether a bare number is dimensionless (True)
    or stands for a value whose dimension is unknown (False: a parameter
    given as a number on an element, or a student who writes numbers).
    ``roles`` says in words where a symbol's dimension comes from; ``fits`` is
    False when a value as the author wrote it does not have its role's dimension
    (``value = "k + 1"`` on a damper): then no term can be blamed.
    """

    def __init__(self, symbols, variables, roles=None, numbers=True, time=None, fits=True):
        self.symbols = dict(symbols)
        self.variables = dict(variables)
        self.roles = dict(roles or {})
        self.numbers = numbers
        self.time = time
        self.fits = fits

    def with_numbers(self, numbers):
        return Dimensions(self.symbols, self.variables, self.roles, numbers, self.time,
                          self.fits)

    def of(self, expr, extra=None):
        """The dimension of ``expr`` (None when it depends on something of
        unknown dimension); raises :class:`DimensionMismatch` for a sum
        whose terms differ, or a function (exp, sin) of an argument that is
        not dimensionless. ``extra`` maps more symbols to dimensions
        (``s`` of the Laplace or operator domain: 1/s)."""
        return self._of(expr, extra or {})

    def _of(self, e, extra):
        if e.is_Number or e.is_NumberSymbol or e is sympy.I:
            if e == 0:
                return UNKNOWN            # zero has every dimension
            # a sign is no value; other numbers may stand for a parameter's value
            known = self.numbers or e.is_NumberSymbol or e in (1, -1)
            return DIMENSIONLESS if known else UNKNOWN
        if e.is_Symbol:
            if e in extra:
                return extra[e]
            if self.time is not None and e == self.time:
                return _TIME_DIM
            return self.symbols.get(e, UNKNOWN)
        if isinstance(e, sympy.Add):
            return self._sum(e, e.args, extra)
        if isinstance(e, sympy.Mul):
            d, known = DIMENSIONLESS, True
            for f in e.args:
                fd = self._of(f, extra)
                if fd is UNKNOWN:
                    known = False
                elif known:
                    d = d * fd
            return d if known else UNKNOWN
        if isinstance(e, sympy.Pow):
            b, x = e.args
            bd = self._of(b, extra)
            if x.is_Rational:
                return UNKNOWN if bd is UNKNOWN else bd ** Fraction(int(x.p), int(x.q))
            xd = self._of(x, extra)
            self._dimensionless(x, xd, e)
            self._dimensionless(b, bd, e)
            return DIMENSIONLESS
        if isinstance(e, sympy.Derivative):
            d = self._of(e.expr, extra)
            for v, k in e.variable_count:
                vd = self._of(v, extra)
                if d is UNKNOWN or vd is UNKNOWN:
                    return UNKNOWN
                d = d / vd ** int(k)
            return d
        if isinstance(e, sympy.Eq):
            return self._sum(e, [e.lhs, e.rhs], extra, what="equation")
        if isinstance(e, sympy.DiracDelta):
            ad = self._of(e.args[0], extra)
            k = int(e.args[1]) if len(e.args) > 1 else 0
            return UNKNOWN if ad is UNKNOWN else ad ** -(k + 1)
        if isinstance(e, sympy.Heaviside):
            self._of(e.args[0], extra)
            return DIMENSIONLESS
        if isinstance(e, sympy.Abs):
            return self._of(e.args[0], extra)
        if isinstance(e, _DIMENSIONLESS_FUNCTIONS):
            a = e.args[0]
            self._dimensionless(a, self._of(a, extra), e)
            return DIMENSIONLESS
        if isinstance(e, sympy.core.function.AppliedUndef):
            return self.variables.get(e.func.__name__, UNKNOWN)
        return UNKNOWN

    def _dimensionless(self, arg, d, whole):
        if not self.numbers and self.time is not None and arg.free_symbols <= {self.time}:
            return      # exp(-2*t) with numbers: the 2 stands for a rate in 1/s
        if d is not UNKNOWN and not d.dimensionless:
            raise DimensionMismatch(whole, [(arg, d)], what="argument of")

    def _sum(self, e, args, extra, what="sum"):
        seen = []
        for term in sample_terms(list(args)):
            d = self._of(term, extra)
            if d is not UNKNOWN:
                seen.append((term, d))
        if not seen:
            return UNKNOWN
        if any(d != seen[0][1] for _, d in seen):
            raise DimensionMismatch(e, seen, what=what)
        return seen[0][1]


def expression_dimension(expr, dims, extra=None):
    """``dims.of(expr, extra)``: see :meth:`Dimensions.of`."""
    return dims.of(expr, extra)
