# The documentation site: `make docs` (mkdocs build --strict -d site). Pages are docs/*.md;
# the API reference (docs/api/) is generated from the numpy-style docstrings by mkdocstrings.
site_name: leggedhybrid
site_description: Planar legged robots as hybrid systems (Sobotka 2007, Hareide 2014)
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  hooks/
  gallery/img/**
  !gallery/img/**/*.png
  !gallery/img/**/*.gif
validation:            # under --strict every broken link or anchor fails the build
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - navigation.top
    - search.highlight
    - search.suggest
    - content.code.copy
  palette:
    - scheme: default
      toggle: {icon: material/brightness-7, name: Dark mode}
    - scheme: slate
      toggle: {icon: material/brightness-4, name: Light mode}

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            docstring_options:
              ignore_init_summary: true
              warn_unknown_params: false
            show_source: false
            show_root_heading: false     # the page's title names the module
            show_root_full_path: true
            show_submodules: false
            show_if_no_docstring: true
            members_order: [__all__, source]
            summary: {attributes: true, functions: true, classes: true, modules: false}
            show_symbol_type_heading: true
            show_symbol_type_toc: true
            merge_init_into_class: true
            separate_signature: true
            show_signature_annotations: false
            filters: ["!^_", "^__call__$"]   # public names, and the call of callable objects (PoincareMap(z))
            heading_level: 2

hooks:
  - docs/hooks/gallery.py
  - docs/hooks/rst_roles.py      # :func:`x` in docstrings as code (and links for full paths)

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
      slugify: !!python/object/apply:pymdownx.slugs.slugify {kwds: {case: lower}}   # GitHub's anchors (Poincaré keeps its é)
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.details

extra_javascript:
  - javascripts/mathjax.js
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js

nav:
  - Home: index.md
  - Getting started:
      - Tutorial: tutorial.md
      - Writing a robot: writing_a_robot.md
      - Vocabulary: vocabulary.md
      - Gallery: gallery.md
      - Reproduced results: reproduction.md
  - Robots:
      - Compass gait: models/compass_gait.md
      - Monoped: models/monoped.md
      - Gymnast: models/gymnast.md
      - Humanoid: models/humanoid.md
      - SemiQuad: models/semiquad.md
      - Rimless wheel: models/rimless_wheel.md
      - Three-link walker: models/three_link.md
  - Simulation:
      - Mechanics: mechanics.md
      - Hybrid systems: hybrid.md
  - Planning & gait design:
      - Periodic motion planning: planning.md
      - Virtual holonomic constraints: vhc.md
  - Stability:
      - Poincaré maps and limit cycles: analysis.md
      - Stability maps: stability_maps.md
  - Control:
      - Computed torque and PFL: control.md
      - Balance (ZMP invariance): balance.md
      - Transverse linearisation: transverse.md
  - Contact models: contact_models.md
  - Studies:
      - Monoped: monoped_studies.md
      - Gymnast: gymnast_studies.md
      - SemiQuad Appendix A: semiquad_appendix_a.md
      - SemiQuad zero dynamics: semiquad_zero_dynamics.md
      - SemiQuad robustness: semiquad_robustness.md
  - Engine & benchmarks:
      - The engine: engine.md
      - Benchmarks: benchmarks.md
  - API:
      - api/index.md
      - leggedhybrid: api/leggedhybrid.md
      - mechanics: api/mechanics.md
      - models: api/models.md
      - hybrid: api/hybrid.md
      - analysis: api/analysis.md
      - planning: api/planning.md
      - planning.vhc: api/planning_vhc.md
      - control: api/control.md
      - transverse: api/transverse.md
      - contact: api/contact.md
      - studies: api/studies.md
      - viz: api/viz.md
      - io: api/io.md
