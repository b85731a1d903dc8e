site_name: auvftc
site_description: Fault-tolerant trajectory-tracking control of underwater vehicles in Python
repo_name: auvftc
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      toggle: {icon: material/brightness-7, name: dark mode}
    - scheme: slate
      toggle: {icon: material/brightness-4, name: light mode}
hooks:
  - docs/hooks.py
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            docstring_options:
              warn_unknown_params: false
              warn_missing_types: false
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            members_order: source
            show_signature_annotations: false
            separate_signature: true
            merge_init_into_class: true
            filters: ["!^_"]
markdown_extensions:
  - admonition
  - attr_list
  - def_list
  - tables
  - toc: {permalink: true}
  - pymdownx.details
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - mkdocs-click
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Concepts:
      - concepts/index.md
      - Data flow of one run: concepts/data-flow.md
      - Frames and conventions: concepts/frames.md
      - True plant and nominal model: concepts/plant-and-model.md
      - Batching: concepts/batching.md
      - Output files: concepts/output-files.md
  - Methods:
      - methods/index.md
      - RNN model-inversion SMC + sliding-mode observer: methods/rnn-smc-smo.md
      - Adaptive SMO + RNN integral SMC (and comparison observers): methods/asmo-rnn-ismc.md
      - Adaptive-reaching-law NTSMC + wavelet denoising: methods/arl-ntsmc.md
      - Adaptive MIMO-ESO + integral SMC: methods/eso-ismc.md
      - Adaptive FTESO + fixed-time SMC with anti-saturation: methods/fixed-time-fteso.md
  - Vehicles:
      - vehicles/index.md
      - ODIN: vehicles/odin.md
      - Beaver 2: vehicles/beaver2.md
      - RexROV (ROPOS stand-in): vehicles/rexrov_ropos.md
      - 60 kg pool robot: vehicles/pool_robot_60kg.md
      - 70 kg torpedo: vehicles/torpedo_70kg.md
      - BlueROV2 Heavy: vehicles/bluerov2_heavy.md
  - Tutorials:
      - tutorials/index.md
      - Run and compare: tutorials/run-and-compare.md
      - Write a scenario: tutorials/write-a-scenario.md
      - Define your own vehicle: tutorials/define-a-vehicle.md
      - Write your own controller: tutorials/write-a-controller.md
      - Run a campaign (local and Dask): tutorials/campaigns.md
  - CLI reference: cli.md
  - API reference:
      - api/index.md
      - auvftc: api/auvftc.md
      - Scenarios: api/scenario.md
      - Simulation and results: api/simulation.md
      - Vehicles: api/vehicle.md
      - Controllers: api/controllers.md
      - Observers: api/observers.md
      - World (environment, sensors, faults, filters, references): api/world.md
      - Metrics and units: api/metrics.md
      - Campaigns: api/campaign.md
