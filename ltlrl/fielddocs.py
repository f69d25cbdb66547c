"""The docstrings written under dataclass fields, read from the source (for CLI help and docs).

Python keeps no run-time trace of a string literal under a field, so the class's source is
parsed; without the source (a frozen build) every field's text is empty.
"""

from __future__ import annotations

import ast
import inspect
import textwrap
from functools import cache

__all__ = ["field_docs"]


@cache
def field_docs(cls: type) -> dict[str, str]:
    """``{field name: its docstring, whitespace collapsed}`` for every documented field."""
    try:
        source = textwrap.dedent(inspect.getsource(cls))
    except (OSError, TypeError):
        return {}
    body = ast.parse(source).body[0]
    docs: dict[str, str] = {}
    statements = getattr(body, "body", [])
    for stmt, after in zip(statements, statements[1:]):
        if (isinstance(stmt, ast.AnnAssign) and isinstance(stmt.target, ast.Name)
                and isinstance(after, ast.Expr) and isinstance(after.value, ast.Constant)
                and isinstance(after.value.value, str)):
            docs[stmt.target.id] = " ".join(after.value.value.split())
    return docs
