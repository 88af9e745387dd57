"""symdyn's version, in one place: read by the package, the command line, the JSON result and
the build's record (a module of its own, so that none of them imports the package's top)."""

__version__ = "0.1.0"
