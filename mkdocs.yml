site_name: tavmodel
site_description: Flight dynamics of a trans-atmospheric vehicle in non-dimensional form, as a Python library and FMI 2.0 / 3.0 FMUs
docs_dir: docs
strict: true

theme:
  name: material
  font: false
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

hooks:
  - tools/mkdocs_hooks.py

markdown_extensions:
  - toc:
      permalink: true
  - admonition
  - attr_list
  - tables
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.inlinehilite

extra_css:
  - stylesheets/extra.css

extra_javascript:
  - javascripts/mathjax.js
  # MathJax 3 served from the site (tools/mkdocs_hooks.py: MATHJAX_FILES), no CDN
  - javascripts/mathjax/tex-chtml.js

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_root_heading: false
            show_root_toc_entry: false
            heading_level: 2
            members_order: source
            filters: public
            show_if_no_docstring: true
            show_source: true
            separate_signature: true
            merge_init_into_class: true

# Pages listed in PLANNED_PAGES of tools/mkdocs_hooks.py are left out of the navigation until
# their files exist; pages listed in its INCLUDED are files from elsewhere in the repository,
# shown as they are; every other entry must name a page of docs/.
nav:
  - Home: index.md
  - The model:
      - Scales and the two numbers: model/scales.md
      - Equations of motion: model/equations.md
      - Closed forms: model/closed-forms.md
      - Validity limits: model/validity.md
      - Planets: model/planets.md
      - Model fidelity: fidelity.md
      - "Level 5: three dimensions": fidelity-3d.md
      - Corrections to the paper: model/paper-corrections.md
  - The FMU:
      - FMU reference: fmu-reference.md
      - FMI 3.0: fmi3.md
      - Importers: importers.md
      - C and C++ hosts: hosts.md
      - Reliability promises: reliability.md
      - The native FMU: native.md
  - The tav tools:
      - The tav command: tools.md
      - Worked examples: examples.md
      - System co-simulation (SSP): ssp.md
      - Untrusted input and limits: untrusted-input.md
  - Performance:
      - Benchmarks: benchmarks.md
      - Changing inputs: performance.md
      - Full benchmark results: benchmarks/results.md
  - API reference:
      - api/index.md
      - tavmodel.scales: api/scales.md
      - tavmodel.planets: api/planets.md
      - tavmodel.atmosphere: api/atmosphere.md
      - tavmodel.equations: api/equations.md
      - tavmodel.spherical: api/spherical.md
      - tavmodel.spherical3d: api/spherical3d.md
      - tavmodel.closed_forms: api/closed_forms.md
      - tavmodel.integrator: api/integrator.md
      - tavmodel.flight: api/flight.md
      - tavmodel.planet_flight: api/planet_flight.md
      - tavmodel.parameters: api/parameters.md
      - tavmodel.codes: api/codes.md
      - tavmodel.checks: api/checks.md
      - fmu_src (the FMUs' Python code): api/fmu_src.md
      - tavfmi (the FMUs' FMI layer): api/tavfmi.md
  - Developer guide: developer-guide.md
  - Design decisions: design-decisions.md
  - Changelog: changelog.md
  - References: references.md
  - About these pages: about-docs.md
