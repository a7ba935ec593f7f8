site_name: pysilo
site_description: Continuum (mu(I)) simulation of granular silos with inserts, on OpenFOAM
docs_dir: docs
site_dir: .build/site
strict: true
theme:
  name: material
  features: [navigation.sections, navigation.top, search.highlight, content.code.copy]
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - The model: model.md
  - Configuration: configuration.md
  - A run and its results: results.md
  - Units and materials: engineering.md
  - Geometry and meshing: geometry.md
  - The extensions: extensions.md
  - The solver: solver.md
  - Studies: studies.md
  - The optimiser: optimiser.md
  - 3d bins: bin.md
  - Accuracy and cost: accuracy.md
  - Validation records:
      - validation/index.md
      - Time-step study: validation/timestep-study.md
      - "Start of both: narrow silo": validation/start-both-narrow.md
      - "Start of both: reference silo": validation/start-both-reference.md
      - Extension study: validation/extensions.md
  - API: api.md
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            show_source: false
            docstring_style: sphinx
            show_root_heading: true
validation:
  links:
    not_found: warn
    anchors: warn
