site_name: prlearn
site_description: Learning and classical methods for partially resolved space objects
docs_dir: docs
exclude_docs: |
  _hooks/
strict: true
theme:
  name: material
  features: [navigation.sections, content.code.copy]
hooks:
  - docs/_hooks/config_reference.py
  - docs/_hooks/readme_results.py
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            show_source: false
            docstring_style: sphinx
            show_root_heading: true
            members_order: source
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Getting started: index.md
  - What to expect: results.md
  - Guides:
      - Recognise frames: guides/recognize.md
      - Your own meshes: meshes.md
      - Train, evaluate, export: guides/train.md
      - Classical baselines: guides/baselines.md
      - Datasets: datasets.md
      - Scaling out: scale.md
  - Science:
      - The CNN recogniser: recognition.md
      - "The CNN recogniser: results": recognition_results.md
      - "Real shape models: results": real_meshes.md
      - Centre of intensity: coi.md
      - Keypoints on meshes: keypoints.md
      - Pose tracking: pose.md
      - Shape from silhouette: shape.md
  - Reference:
      - Configuration: reference/configuration.md
      - Python API: reference/api.md
      - Architecture: architecture.md
      - Robustness: robustness.md
