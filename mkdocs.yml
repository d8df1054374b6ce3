site_name: snake_dqn
site_description: Deep Q-learning of snake-robot gaits on geometric-mechanics models (Shi, Dear, Kelly, IFAC 2020)
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            show_source: false
            show_root_heading: true
            members_order: source
            docstring_style: google
            # the docstrings name each argument's type in prose where the signature has no annotation
            docstring_options:
              warn_missing_types: false
            show_if_no_docstring: false
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
validation:
  links:
    absolute_links: ignore
    unrecognized_links: warn
  omitted_files: ignore
nav:
  - Getting started:
      - Install and quickstart: index.md
      - First results: first_results.md
  - User guide:
      - Training: training.md
      - Configuration: configuring.md
      - Sweeps and clusters: sweeps.md
      - Evaluation and the policy API: evaluation.md
      - The environments with Gymnasium: environments.md
      - Extending: extending.md
  - Results:
      - The paper:
          - Reproducing the paper: reproducing.md
          - The yardstick: yardstick.md
          - The robot models: robots.md
          - Choices where the paper is silent: choices.md
      - What learns:
          - What learns, and how reliably: learning.md
          - The released code: released_code.md
          - Two engines and your own networks: engines.md
          - Benchmarks: benchmarks.md
          - Against Stable-Baselines3: baselines.md
      - Past the paper:
          - Navigation: navigation.md
          - More joints: nlink.md
          - Physics and transfer: physics.md
          - Gaits a robot can use: robot_ready.md
          - Robustness: robustness.md
          - Swimmer-v5: swimmer_v5.md
  - Reference:
      - Configuration keys: configuration.md
      - API: api.md
      - The package's layers: layers.md
      - Make targets: make.md
