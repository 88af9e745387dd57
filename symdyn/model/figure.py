"""The ``[figure]`` table of a problem file: layout hints for the drawing of the system.

``order`` (nodes or masses, left to right), ``below``/``above`` (elements to
ground drawn to a floor/ceiling), ``direction`` (``right``, ``up``, ``down``)
and ``labels`` (element name -> text). Read by the problem reader, which
reports every fault with the file, line and key (``figure.below``, ...).
"""

from __future__ import annotations

from .elements_reader import nearest

__all__ = ["read_figure", "FIGURE_KEYS", "FIGURE_DIRECTIONS", "MAX_LABEL"]

#: The keys of ``[figure]`` and the directions of a row.
FIGURE_KEYS = ("order", "below", "above", "direction", "labels")
FIGURE_DIRECTIONS = ("right", "up", "down")
#: The longest label ``[figure] labels`` may give.
MAX_LABEL = 40


def read_figure(reader, raw, elements):
    """The ``[figure]`` table, read with the problem reader ``reader`` (its ``fail``, ``loc``): ``order`` (node or mass names, left to right),
    ``below``/``above`` (elements to ground drawn to a floor/ceiling),
    ``direction`` and ``labels`` (element name -> text)."""
    if not isinstance(raw, dict):
        reader.fail("expected a [figure] table", key="figure")
        return {}
    names = [e.name for e in elements]
    nodes = {n for e in elements for n in e.nodes}
    out = {}
    for k, v in raw.items():
        key, line = f"figure.{k}", reader.loc.key("figure", k)
        if k not in FIGURE_KEYS:
            reader.fail(f"unknown key {k!r}", key=key, line=line,
                      hint=nearest(k, FIGURE_KEYS, reader) or "one of " + ", ".join(FIGURE_KEYS))
            continue
        if k == "direction":
            if v not in FIGURE_DIRECTIONS:
                reader.fail(f"the direction must be one of {', '.join(FIGURE_DIRECTIONS)}, "
                          f"not {v!r}", key=key, line=line)
                continue
            out[k] = v
        elif k == "labels":
            if not isinstance(v, dict):
                reader.fail("expected a table of element name = label", key=key, line=line)
                continue
            good = {}
            for name, text in v.items():
                if name not in names:
                    reader.fail(f"{name!r} names no element", key=f"{key}.{name}", line=line,
                              hint=nearest(name, names, reader))
                elif not isinstance(text, str) or not text.strip() \
                        or len(text) > MAX_LABEL or "\n" in text:
                    reader.fail(f"a label is one line of text of at most {MAX_LABEL} "
                              "characters", key=f"{key}.{name}", line=line)
                else:
                    good[name] = text
            out[k] = good
        else:
            if not isinstance(v, list) or not all(isinstance(x, (str, int)) and
                                                  not isinstance(x, bool) for x in v):
                reader.fail("expected a list of names", key=key, line=line)
                continue
            allowed = names if k != "order" else names + sorted(nodes, key=str)
            bad = [str(x) for x in v if str(x) not in allowed]
            if bad:
                what = "an element" if k != "order" else "a node or an element"
                reader.fail(f"{bad[0]!r} names no {what.split(' ', 1)[1]} of the problem",
                          key=key, line=line, hint=nearest(bad[0], allowed, reader))
                continue
            out[k] = [str(x) for x in v]
    return out
