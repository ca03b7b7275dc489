"""Case files: schema, loading with line numbers, validation."""

from .load import Case, case_from_text, load_case

__all__ = ["Case", "case_from_text", "load_case"]
