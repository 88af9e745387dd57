"""The names of what a sheet can be written as, and for whom (read by the
command line before anything heavy is imported)."""

__all__ = ["FORMATS", "AUDIENCES"]

#: The output formats of a sheet.
FORMATS = ("md", "tex", "pdf", "json", "html")
#: Who a sheet is for: ``key`` (the worked solution) or ``student`` (the
#: problem alone: :mod:`symdyn.presentation.sheet.student`).
AUDIENCES = ("key", "student")
