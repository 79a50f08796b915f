"""Sphinx configuration of the API reference, built from the docstrings.

``python -m sphinx -W -b html docs/reference <out>`` (``tests/test_api_reference.py``
builds it with warnings as errors).
"""

project = "adaptive-interaction"
extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon"]
autodoc_member_order = "bysource"
autodoc_typehints = "none"  # the docstrings give shapes and units; the signatures stay short
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_ivar = True  # a dataclass's Attributes as fields, not a second description
napoleon_custom_sections = [("Parts", "params_style")]  # each package's list of its modules
html_theme = "basic"
