site_name: nanoptera
site_description: Traveling waves (nanopterons) in locally resonant granular crystals
docs_dir: docs
site_dir: site
strict: true
hooks:
  - mkdocs_hooks.py
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - Tutorials:
      - The impact experiment: tutorials/impact.ipynb
      - A nanopteron and its release: tutorials/nanopteron.ipynb
      - A branch in nu and its anti-resonance: tutorials/branch.ipynb
  - User guide:
      - The paper and its equations: paper.md
      - Lattice dynamics: lattice.md
      - Traveling waves: waves.md
      - Stability of waves: stability.md
      - Nanopteron families: families.md
      - Continuation: continuation.md
      - Reduced models: reduced.md
      - Sweeps and the attenuation map: sweeps.md
      - The paper's figures: figures.md
      - Statuses and exit codes: statuses.md
      - Tolerances: tolerances.md
  - API reference:
      - nanoptera.lattice: api/lattice.md
      - nanoptera.waves: api/waves.md
      - nanoptera.families: api/families.md
      - nanoptera.reduced: api/reduced.md
      - nanoptera.sweeps: api/sweeps.md
      - continuation: api/continuation.md
      - nanoptera.stability: api/stability.md
      - nanoptera.emergent: api/emergent.md
      - nanoptera.figures: api/figures.md
      - Units and machine settings: api/machine.md
  - Validation:
      - Lattice: validation/lattice.md
      - Traveling waves: validation/waves.md
      - The emergent pulse: validation/emergent.md
      - Families: validation/families.md
      - Continuation: validation/continuation.md
      - Reduced models: validation/reduced.md
      - Sweeps: validation/sweeps.md
      - Stability: validation/stability.md
      - Tolerances: validation/tolerances.md
      - Faults: validation/faults.md
  - Benchmarks:
      - Lattice: benchmarks/lattice.md
      - Traveling waves: benchmarks/waves.md
      - Families: benchmarks/families.md
      - Continuation: benchmarks/continuation.md
      - Continuation against AUTO-07p: benchmarks/auto.md
      - Reduced models: benchmarks/reduced.md
      - Sweeps: benchmarks/sweeps.md
      - Start-up and compilation: benchmarks/startup.md
      - Stability: benchmarks/stability.md
      - Stability chart: benchmarks/chart.md
  - For developers:
      - Contributing: CONTRIBUTING.md
      - Architecture: ARCHITECTURE.md
      - Internal interfaces: INTERFACES.md
plugins:
  - search
  - mkdocs-jupyter:
      execute: false
      include_source: true
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            members_order: source
            heading_level: 2
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - admonition
  - pymdownx.superfences
