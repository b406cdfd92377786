# The documentation site: `mkdocs build --strict` (tests/test_docs.py builds it in the test suite);
# `mkdocs serve` to read it locally. Pages from docs/, the API reference from the docstrings.
site_name: regmpc
site_description: Model-based RL with trajectory optimisation regularised by denoising autoencoders, for Stable-Baselines3
docs_dir: docs
site_dir: site
strict: true
nav:
  - Home: index.md
  - Install: install.md
  - The Python API: guide.md
  - The command line: cli.md
  - Environments: environments.md
  - Architecture: architecture.md
  - API reference: api.md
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
            members_order: source
            show_if_no_docstring: false
