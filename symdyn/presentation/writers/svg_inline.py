"""A figure's SVG made fit to stand inside an HTML page.

Reads the SVG text symdyn's figures write (the linear graph, the response
sketch, the drawing of the system) and returns one ``<svg>`` element for an
HTML page: only drawing elements and presentation attributes pass (no
script, no ``foreignObject``, no event handler, no link or ``url()`` leaving
the figure), every ``id`` is prefixed so that two figures of one page never
share one, and the figure is labelled (``role="img"``, a ``<title>`` that says
what it shows). The text is parsed and written again by the XML library, so
whatever a label holds is escaped.

>>> out = inline_svg('<svg xmlns="http://www.w3.org/2000/svg" width="10pt" height="5pt" '
...                  'onload="x()"><script>x()</script><text>a&lt;b</text></svg>', "A figure", "f1")
>>> "script" in out or "onload" in out, "<title>A figure</title>" in out, "a&lt;b" in out
(False, True, True)
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

__all__ = ["inline_svg"]

_SVG = "http://www.w3.org/2000/svg"
_XLINK = "http://www.w3.org/1999/xlink"
_ELEMENTS = frozenset({"svg", "g", "rect", "circle", "ellipse", "line", "path", "polygon",
                       "polyline", "text", "tspan", "title", "desc", "defs", "marker", "use",
                       "clipPath", "linearGradient", "radialGradient", "stop", "symbol"})
_URL = re.compile(r"url\(\s*(?!['\"]?#)", re.I)


def _local(name):
    return name.rsplit("}", 1)[-1]


def _clean(el, prefix):
    for child in list(el):
        if not isinstance(child.tag, str) or _local(child.tag) not in _ELEMENTS:
            el.remove(child)
            continue
        _clean(child, prefix)
    for key in list(el.attrib):
        name, value = _local(key), el.attrib[key]
        if name.lower().startswith("on") or _URL.search(value):
            del el.attrib[key]
        elif name == "href":
            if not value.startswith("#"):
                del el.attrib[key]
            else:
                el.attrib[key] = "#" + prefix + value[1:]
        elif name == "id":
            el.attrib[key] = prefix + value
        elif "url(#" in value:
            el.attrib[key] = value.replace("url(#", f"url(#{prefix}")


def inline_svg(svg, alt, prefix):
    """``svg`` (a figure's SVG text) as one labelled ``<svg>`` element for a page;
    ``alt``: what it shows; ``prefix``: its ids' prefix, unique in the page."""
    ET.register_namespace("", _SVG)
    ET.register_namespace("xlink", _XLINK)
    root = ET.fromstring(svg)
    _clean(root, prefix + "-")
    for old in [c for c in root if _local(c.tag) == "title"]:
        root.remove(old)
    title = ET.Element(f"{{{_SVG}}}title")
    title.text = alt
    root.insert(0, title)
    root.set("role", "img")
    root.set("aria-label", alt)
    root.set("class", "figure")
    return ET.tostring(root, encoding="unicode")
