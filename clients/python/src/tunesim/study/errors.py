"""The one error type of a study: bad input from the study file, the command line or the cluster.
Its message names the field, the value and what is allowed; the CLI prints it and exits 2."""

from __future__ import annotations


class StudyError(ValueError):
    pass
