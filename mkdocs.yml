site_name: grfdist
site_description: Ground-reaction-force distribution strategies for legged locomotion, side by side on the same equilibrium equations.
docs_dir: docs
theme:
  name: mkdocs
exclude_docs: |
  *.py
hooks:
  - docs/gen_tables.py
nav:
  - Home: index.md
  - Getting started:
      - Robots and generated gaits: robots.md
      - A gait lab's recordings: gait-lab.md
      - "OpenSim: loads and joint moments": opensim.md
      - Control loops, one split per tick: control-loops.md
  - Strategies: strategies.md
  - Metrics and judging rules: metrics.md
  - Runs and outputs: outputs.md
  - Configuration reference: configuration.md
  - Studies and their numbers: studies.md
  - Extending grfdist:
      - Writing a strategy: extend-strategy.md
      - Adding a solver backend: extend-solver.md
      - Adding a motion source: extend-motion-source.md
  - Code layout: layout.md
  - Running the tests: testing.md
  - API reference:
      - Core: api/core.md
      - Metrics: api/metrics.md
      - Testing a strategy: api/testing.md
      - Extension points: api/extending.md
      - Recorded human walking: api/human.md
markdown_extensions:
  - toc:
      permalink: true
  - admonition
  - tables
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            heading_level: 2
            members_order: source
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            filters: ["!^_"]
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
