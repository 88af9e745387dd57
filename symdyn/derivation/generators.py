"""Ring generators for element values that are no polynomials in the parameters.

The elimination (:mod:`symdyn.derivation.ode`) works in a polynomial ring over the
parameters. A value such as ``2*sqrt(k*M)`` or ``exp(a)`` is no polynomial
in them, but it is a constant of the ODE, so it gets generators of its own:

* a parameter ``p`` that appears under a root ``p**(a/q)`` is replaced by a
  generator ``r = p**(1/L)`` (``L`` the least common multiple of the root
  orders ``q``), so that ``p = r**L`` and ``p**(a/q) = r**(a L/q)``: the ring
  stays a polynomial ring with no relation between its generators, and a
  common factor such as ``sqrt(M) s + sqrt(k)`` is still found;
* any other sub-expression that is no polynomial (``exp(a)``,
  ``sqrt(k + M)``, ``sin(w)``) is one more generator.

>>> M, k, s = sympy.symbols("M k s", positive=True)
>>> g = ring_generators([M, 2 * sympy.sqrt(k * M), k], s, (M, k))
>>> g.exprs
(sqrt(M), sqrt(k))
>>> g.rewrite(M * s**2 + 2 * sympy.sqrt(k * M) * s + k)
_M_root2**2*s**2 + 2*_M_root2*_k_root2*s + _k_root2**2
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy

__all__ = ["Generators", "ring_generators"]


@dataclass(frozen=True)
class Generators:
    """The ring generators after ``s`` and what each stands for.

    ``symbols`` are the generators (a parameter itself, or a Dummy),
    ``exprs`` the expression in the parameters each stands for.
    """

    symbols: tuple
    exprs: tuple
    roots: dict            # parameter -> (generator, L)
    atoms: dict            # sub-expression -> generator

    def rewrite(self, expr):
        """``expr`` in the generators (a polynomial in them where ``expr`` is
        a polynomial in the values the scan saw)."""
        if not expr.free_symbols:
            return expr
        if expr in self.atoms:
            return self.atoms[expr]
        if expr.is_Symbol:
            r = self.roots.get(expr)
            return r[0] ** r[1] if r else expr
        if expr.is_Pow and expr.base in self.roots and expr.exp.is_Rational:
            g, L = self.roots[expr.base]
            return g ** (expr.exp * L)
        return expr.func(*[self.rewrite(a) for a in expr.args])


def _scan(e, s, plain, roots, atoms):
    """Sort the parameters of ``e`` into those it holds as polynomials
    (``plain``), under roots (``roots``: parameter -> lcm of the root
    orders) and the other non-polynomial sub-expressions (``atoms``)."""
    if not e.free_symbols - {s}:
        return
    if e.is_Symbol:
        plain.add(e)
    elif e.is_Add or e.is_Mul:
        for a in e.args:
            _scan(a, s, plain, roots, atoms)
    elif e.is_Pow and e.exp.is_Integer and not e.base.is_Number:
        _scan(e.base, s, plain, roots, atoms)
    elif e.is_Pow and e.exp.is_Rational and e.base.is_Symbol:
        roots[e.base] = sympy.ilcm(roots.get(e.base, 1), e.exp.q)
    else:
        atoms.setdefault(e, None)


def ring_generators(exprs, s, params):
    """The :class:`Generators` of the numerators and denominators ``exprs``
    (in ``s`` and the parameters ``params``), or None when every one is a
    polynomial in the parameters (the ring's generators are then the
    parameters themselves)."""
    plain, roots, atoms = set(), {}, {}
    for e in exprs:
        _scan(e, s, plain, roots, atoms)
    if not roots and not atoms:
        return None
    symbols, exprs_of, root_map, atom_map = [], [], {}, {}
    for p in params:
        if p in roots:
            g = sympy.Dummy(f"{p.name}_root{roots[p]}")
            root_map[p] = (g, roots[p])
            symbols.append(g)
            exprs_of.append(p ** sympy.Rational(1, roots[p]))
        elif p in plain:
            symbols.append(p)
            exprs_of.append(p)
    for k, a in enumerate(sorted(atoms, key=sympy.default_sort_key)):
        g = sympy.Dummy(f"c{k}")
        atom_map[a] = g
        symbols.append(g)
        exprs_of.append(a)
    return Generators(tuple(symbols), tuple(exprs_of), root_map, atom_map)
