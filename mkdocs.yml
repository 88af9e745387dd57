# The reference, built with plain mkdocs: `mkdocs serve` (or `mkdocs build --strict`).
# tests/docs/test_mkdocs.py builds it strictly: a warning (a broken link or anchor) fails.
site_name: symdyn
site_description: Textbook-quality worked solutions for lumped-parameter system dynamics (linear graphs)
docs_dir: docs
theme:
  name: readthedocs
extra_css:
  - css/extra.css
strict: true
validation:
  nav:
    omitted_files: warn
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - fenced_code
nav:
  - Home: index.md
  - The problem file: problem-file.md
  - Commands: commands.md
  - The sheet on the web and in a notebook: html.md
  - Checking a hand derivation: checking.md
  - The energy method: energy.md
  - The JSON result: json.md
  - Routes to the equations: routes.md
  - The frequency response: frequency.md
  - Running a course: course.md
  - Exporting to a course platform: export.md
  - Drawing the system: drawing.md
  - The figures: figures.md
  - From Python: python.md
  - Limits and safety: limits.md
  - Performance: performance.md
  - Architecture: architecture.md
