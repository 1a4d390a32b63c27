site_name: hmmotion
site_description: Learning, generating and recognising robot motions from demonstrations with hidden Markov models
docs_dir: docs
site_dir: build/site
strict: true
theme:
  name: material
  font: false  # no web fonts fetched by the pages: the site works offline
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [python]
          options:
            docstring_style: numpy
            members_order: source
            show_source: false
            show_root_heading: true
            show_signature_annotations: false
            separate_signature: true
            merge_init_into_class: true
            filters: ["!^_"]
            heading_level: 2
nav:
  - Home: index.md
  - Getting started: tutorials/getting_started.md
  - Tutorials:
      - Reference points (seed 000): tutorials/seed000_reference_points.md
      - Particle controller (seed 001): tutorials/seed001_particle_controller.md
      - Movement library (seed 002): tutorials/seed002_movement_library.md
      - Association (seed 003): tutorials/seed003_association.md
  - The papers' equations: papers.md
  - Results: results.md
  - Architecture: architecture.md
  - Reliability: reliability.md
  - API reference:
      - GaussianHMM and classifier: api/hmm.md
      - Trajectories and generation: api/generation.md
      - Reference-point motions (seed 000): api/reference.md
      - Robots, simulation, control (seed 001): api/control.md
      - Movements and affordances (seed 002): api/perception.md
      - Markerless motion capture (seed 002): api/markerless.md
      - Association (seed 003): api/association.md
      - Inverse kinematics: api/ik.md
      - hmmlearn drop-in: api/compat.md
      - Figures, viewer, parallel: api/tools.md
  - Design notes:
      - affordance: notes/affordance.md
      - association: notes/association.md
      - build: notes/build.md
      - compat: notes/compat.md
      - control: notes/control.md
      - core: notes/core.md
      - distributed: notes/distributed.md
      - experiments: notes/experiments.md
      - frames: notes/frames.md
      - hmm: notes/hmm.md
      - ik: notes/ik.md
      - io: notes/io.md
      - movement: notes/movement.md
      - perception: notes/perception.md
      - python_api: notes/python_api.md
      - robot: notes/robot.md
      - trajectory: notes/trajectory.md
hooks:
  - tools/mkdocs_hooks.py
