"""FMU infrastructure: the builders of the native FMUs, the modelDescription writer.

Importing this package is cheap; the builders import fmpy lazily.
"""

from seatmodel.fmu.model_description import write_model_description

__all__ = ["write_model_description"]
