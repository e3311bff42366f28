"""FMU infrastructure: pythonfmu slave base, modelDescription writer, FMU builder.

Importing this package is cheap; ``builder`` imports pythonfmu / fmpy lazily.
"""

from seatmodel.fmu.model_description import write_model_description

__all__ = ["write_model_description"]
