# The documentation site: `mkdocs build --strict` (pip install ".[docs]"). It builds offline: no
# plugin fetches anything, and the theme's web fonts are off (the system's fonts are used).
site_name: jumpcheck
site_description: Check jump conditions at moving discontinuities in strings, sheets and elastica
repo_url: https://github.com/jumpcheck/jumpcheck
edit_uri: ""
docs_dir: docs
site_dir: site
strict: true
# the griffe extension of the API reference, not a page
exclude_docs: |
  _ext/

theme:
  name: material
  font: false
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

nav:
  - Home: index.md
  - Tutorial:
      - Getting started: tutorial/getting-started.md
  - How-to guides:
      - Check a MuJoCo run: how-to/mujoco.md
      - Check a PyElastica run: how-to/pyelastica.md
      - CI, pre-commit and pytest: how-to/ci.md
      - HDF5, Zarr and netCDF: how-to/containers.md
      - Batches and Dask: how-to/dask.md
      - Your own Lagrangian: how-to/lagrangian.md
      - Check a sheet line from fields: how-to/sheet-fields.md
      - Iterate quickly on a long record: how-to/long-records.md
      - Use the library: how-to/library.md
      - Draw plots: how-to/plots.md
  - Explanation:
      - Strings, and what every body shares: explanation/strings.md
      - Sheets: explanation/sheets.md
      - Sheet tips: explanation/sheet-tips.md
      - The elastica: explanation/elastica.md
      - Extraction and uncertainty: explanation/extraction.md
      - Verdicts on simulation output: explanation/verdicts.md
      - Files from anywhere: explanation/untrusted-input.md
      - Architecture: explanation/architecture.md
  - Reference:
      - Command line: reference/cli.md
      - File formats and schemas: reference/formats.md
      - Report keys: reference/report.md
      - Output formats: reference/output-formats.md
      - Exit codes: reference/exit-codes.md
      - Configuration: reference/configuration.md
      - Python API: reference/api.md
      - Specification: reference/spec.md
      - Sheet tips (formulation): reference/tips.md
      - Benchmarks: reference/benchmarks.md
  - Contributing: contributing.md

validation:
  nav:
    omitted_files: warn
    not_found: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - mkdocs-click

plugins:
  - search
  - autorefs
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: sphinx
            extensions:
              - docs/_ext/rest_docstrings.py:RestDocstrings
            show_source: false
            show_root_heading: true
            show_symbol_type_heading: true
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
            heading_level: 2
