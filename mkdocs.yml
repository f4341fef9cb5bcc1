site_name: vts_rl
site_description: An RL benchmark on a variable torsion stiffness actuator, against the model-based side and the optimum
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features: [navigation.sections, content.code.copy]
hooks:
  - mkdocs_hooks.py
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          options:
            docstring_style: sphinx
            show_source: false
            heading_level: 3
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Environments: environments.md
  - Rules: rules.md
  - Leaderboards:
      - Benchmark v2: leaderboards/v2.md
      - "broad_band test set": leaderboards/broad.md
      - Benchmark v1: leaderboards/v1.md
      - "v1: stiffness agent, five seeds": leaderboards/v1-stiffness-seeds.md
      - "v1 nominal: the optimum on every episode": leaderboards/optimal.md
  - Results: results.md
  - Submit an agent: submit.md
  - Baselines and the optimum: baselines.md
  - The optimum in detail: optimal.md
  - Training: training.md
  - Model and paper: model.md
  - Physics: physics.md
  - Speed: speed.md
  - API: api.md
exclude_docs: |
  *.gz
