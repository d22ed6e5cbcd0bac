site_name: lor_sim
site_description: >-
  Learning by observation and reinforcement: the paper "A unified framework for imitation-like
  behaviors" as software, with a MuJoCo robot that demonstrates and imitates its recycling game.
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - search.highlight
    - content.code.copy
  palette:
    - scheme: default
      primary: teal

nav:
  - Home: index.md
  - The game: game.md
  - The methods: methods.md
  - Results:
      - Tables 1-4 and beyond: results.md
      - Table 3 as a distribution: table3_sweep.md
      - The experiments on the robot: physics_results.md
  - The robot:
      - The physics world: world.md
      - Physics in detail: physics.md
  - Perception:
      - The imitator watches: watch.md
      - Perception in detail: perception.md
  - The studio: studio.md
  - Ray and Minari: scale-out.md
  - Benchmarks: benchmarks.md
  - Reference:
      - Commands: commands.md
      - Command-line reference: cli.md
      - The Python API: api-guide.md
      - API reference: api.md
  - Layout: layout.md
  - Changelog: changelog.md

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            heading_level: 2
            members_order: source
            filters: ["!^_"]

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: info
