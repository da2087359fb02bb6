# Jupyter Book 1 configuration. Build from the repository root:
#   jupyter-book build . --config book/_config.yml --toc book/_toc.yml   (or: make book)
title: "Three theses in reinforcement learning, reproduced"
author: "The thesis_lib authors"
copyright: "2026"
only_build_toc_files: true
exclude_patterns: [".venv", "_build", ".cache", ".git", ".pytest_cache", ".hypothesis", ".ci", "tests", "src", "**.ipynb_checkpoints"]

execute:
  execute_notebooks: cache
  timeout: 3600
  allow_errors: false
  run_in_temp: false

bibtex_bibfiles:
  - book/references.bib

html:
  use_issues_button: false
  use_repository_button: false
  use_edit_page_button: false
  use_multitoc_numbering: true
  comments:
    hypothesis: false
    utterances: false

launch_buttons:
  notebook_interface: classic
  binderhub_url: ""
  jupyterhub_url: ""
  thebe: false
  colab_url: ""

parse:
  myst_enable_extensions:
    - amsmath
    - colon_fence
    - dollarmath
    - substitution
    - deflist

sphinx:
  extra_extensions:
    - sphinx_proof
    - thesis_lib.sphinxext
  config:
    nb_execution_raise_on_error: true
    nb_execution_show_tb: true
    nb_ipywidgets_js: {}
    bibtex_reference_style: author_year
    myst_substitutions: {}
    html_show_copyright: false
    suppress_warnings: ["myst.domains"]
