"""What every HTML page symdyn writes must hold, read with the standard
library's HTML parser (no symdyn code): the elements and attributes it
holds, its ids and in-page links, its headings, its text."""

from __future__ import annotations

import re
from html.parser import HTMLParser

#: the elements a page may hold: the page, its prose and tables, MathML, SVG
ALLOWED = {
    "html", "head", "meta", "title", "style", "body", "main", "nav", "ul", "ol", "li", "a",
    "p", "h1", "h2", "h3", "h4", "h5", "h6", "strong", "em", "code", "pre", "br", "hr",
    "span", "div", "table", "thead", "tbody", "tr", "th", "td",
    "math", "mrow", "mi", "mn", "mo", "ms", "mtext", "mspace", "msub", "msup", "msubsup",
    "mfrac", "msqrt", "mroot", "mover", "munder", "munderover", "mtable", "mtr", "mtd",
    "menclose", "mstyle", "mpadded", "mphantom", "semantics", "annotation",
    "svg", "g", "rect", "circle", "ellipse", "line", "path", "polygon", "polyline", "text",
    "tspan", "defs", "marker", "use", "clippath", "symbol",
}


class Page(HTMLParser):
    """A page's elements ``(tag, attrs)``, ids, hrefs, headings and text."""

    def __init__(self, text):
        super().__init__(convert_charrefs=True)
        self.elements, self.ids, self.hrefs, self.headings, self.texts = [], [], [], [], []
        self._stack = []
        self.feed(text)
        self.close()

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        self.elements.append((tag, attrs))
        if "id" in attrs:
            self.ids.append(attrs["id"])
        if tag == "a" and "href" in attrs:
            self.hrefs.append(attrs["href"])
        if re.fullmatch(r"h[1-6]", tag):
            self.headings.append(int(tag[1]))
        self._stack.append(tag)

    def handle_endtag(self, tag):
        if tag in self._stack:
            while self._stack and self._stack.pop() != tag:
                pass

    def handle_data(self, data):
        if not self._stack or self._stack[-1] != "style":
            self.texts.append(data)

    @property
    def text(self):
        return "".join(self.texts)


def check_page(text, allowed_links=()):
    """Assert what every page holds; returns the parsed :class:`Page`."""
    page = Page(text)
    tags = {t for t, _ in page.elements}
    assert tags <= ALLOWED, f"unexpected elements {tags - ALLOWED}"
    assert "merror" not in text
    for tag, attrs in page.elements:
        for k, v in attrs.items():
            assert not k.startswith("on"), (tag, k)
            assert k not in ("src", "srcset", "action", "formaction", "xlink:href"), (tag, k)
            assert "javascript:" not in (v or "").lower(), (tag, k, v)
            assert "url(" not in (v or "") or "url(#" in v, (tag, k, v)
    # no LaTeX left unconverted: no backslash command, no aligned's stray &
    assert not re.search(r"\\[A-Za-z]+", page.text), re.findall(r".{30}\\[A-Za-z]+.{10}",
                                                                    page.text)[:3]
    assert "<mi>&amp;</mi>" not in text and "<mo>&amp;</mo>" not in text
    assert len(page.ids) == len(set(page.ids)), "duplicate ids"
    for h in page.hrefs:
        if h.startswith("#"):
            assert h[1:] in page.ids, f"in-page link {h} has no target"
        else:
            assert h in allowed_links, f"link {h} leaves the page"
    # headings in order: one h1 first, never a level skipped going down
    assert page.headings and page.headings[0] == 1 and page.headings.count(1) == 1
    for a, b in zip(page.headings, page.headings[1:]):
        assert b <= a + 1, f"heading h{b} after h{a}"
    # no blank header cell (axe-core's empty-table-header: a screen reader reads
    # a column by its header; a table without one has no thead)
    assert not re.search(r"<th[^>]*>\s*</th>", text), "a blank table header cell"
    # every figure labelled
    for tag, attrs in page.elements:
        if tag == "svg":
            assert attrs.get("role") == "img" and attrs.get("aria-label"), attrs
    return page
