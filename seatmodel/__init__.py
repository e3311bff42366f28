"""seatmodel: seated-human vibration model (EHM) in MuJoCo, packaged as an FMI 2.0 FMU."""

__version__ = "0.1.0"
