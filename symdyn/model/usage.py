"""What a problem file declares and never uses: a warning, not a fault."""

from __future__ import annotations

import re

from .elements_reader import nearest

__all__ = ["unused_parameters", "output_hint", "typed_decimals"]

_DECIMAL = re.compile(r"[+-]?(\d+\.\d*|\.\d+)([eE][+-]?\d+)?")


def unused_parameters(params, symbols, param_exprs, elements, initial, t_end, file, line_of):
    """A warning for each declared parameter that no element, input,
    initial value, end time or used parameter names (``K`` declared, the
    spring named ``k``: the spring stays symbolic)."""
    used = set()
    for el in elements:
        for attr in ("value", "modulus", "law", "kinetic", "static"):
            used |= getattr(getattr(el, attr, None), "free_symbols", set())
        inp = getattr(el, "input", None)
        if inp is not None:
            for attr in ("amplitude", "frequency", "rate", "expression"):
                used |= getattr(getattr(inp, attr, None), "free_symbols", set())
        for q in getattr(el, "parameters", ()) or ():
            used |= getattr(q, "free_symbols", set())
    for v in initial.values():
        used |= getattr(v, "free_symbols", set())
    used |= getattr(t_end, "free_symbols", set())
    names = {sym: n for n, sym in symbols.items()}
    todo = [names[x] for x in used if x in names]
    seen = set(todo)
    while todo:                  # a used parameter's value uses its parameters
        e = param_exprs.get(todo.pop())
        for x in getattr(e, "free_symbols", ()):
            n = names.get(x)
            if n is not None and n not in seen:
                seen.add(n)
                todo.append(n)
    out = []
    element_names = [el.name for el in elements]
    for name in params:
        if name in seen or name not in symbols or name in element_names:
            continue
        like = [n for n in element_names if n.lower() == str(name).lower()]
        hint = (f"the element is named {like[0]!r}" if like else
                nearest(name, element_names))
        line = line_of(name)
        where = f"{file}:{line}" if file and line else (file or "")
        out.append(f"{where + ': ' if where else ''}key parameters.{name}: the parameter "
                   f"{name!r} is used by no element, input, initial value or other "
                   f"parameter{' (' + hint + ')' if hint else ''}")
    return out


def output_hint(name, elements, known):
    """A suggestion for an output that names nothing, by meaning first: the
    same element's variable of the same role (``T_M``: a mass's force is
    ``F_M``), then the variables of the element named, then, for an element
    that does not exist, the elements there are; the nearest spelling last."""
    from .domains import DOMAINS
    letter, _, who = str(name).partition("_")
    by_name = {el.name: el for el in elements}
    roles = {}            # letter -> "through" / "across" / "displacement", in any domain
    for d in DOMAINS.values():
        roles.setdefault(d.through, "through")
        roles.setdefault(d.across, "across")
        if d.displacement:
            roles.setdefault(d.displacement, "displacement")
    mine = [k for k in known if k.partition("_")[2] == who]
    if who in by_name and mine:
        el = by_name[who]
        role = roles.get(letter)
        pick = {"through": getattr(el, "through", None), "across": getattr(el, "across", None),
                "displacement": next((k for k in mine if k not in (getattr(el, "through", None),
                                                                   getattr(el, "across", None))),
                                     None)}.get(role)
        listed = ", ".join(mine)
        if pick in mine:
            return f"did you mean {pick!r}? the variables of {who} are {listed}"
        return f"the variables of {who} are {listed}"
    if who and who not in by_name:
        same = [n for n in by_name if n.lower() == who.lower()]
        if same and f"{letter}_{same[0]}" in known:
            return f"did you mean {letter + '_' + same[0]!r}? names are case-sensitive"
        near = nearest(who, list(by_name))
        names = ", ".join(by_name)
        return (f"no element is named {who!r}" + (f" ({near})" if near else "")
                + f"; the elements are {names}")
    return nearest(name, known)


def typed_decimals(params, values):
    """``{name: text}`` of the parameters whose value the author typed as a
    decimal number (``0.003``, ``"2.5e-3"``, a TOML float), as typed."""
    out = {}
    for name, raw in params.items():
        if name not in values:
            continue
        if isinstance(raw, float):
            out[name] = repr(raw)
        elif isinstance(raw, str) and _DECIMAL.fullmatch(raw.strip()):
            out[name] = raw.strip()
    return out
