"""Sphinx configuration: the API reference, built from the docstrings (``python -m sphinx -W -b html docs OUT``)."""

project = "lyapcert"
extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon"]
napoleon_google_docstring = False
napoleon_numpy_docstring = True
autodoc_member_order = "bysource"
autodoc_typehints = "description"
exclude_patterns = ["_build"]
html_theme = "alabaster"
