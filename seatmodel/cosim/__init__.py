"""Co-simulation of FMUs: an fmpy-driven fixed-step master and SSP 1.0 import/export."""

from seatmodel.cosim.harness import CoSimulation, Connection, Signal, simulate_system, split_name

__all__ = ["CoSimulation", "Connection", "Signal", "simulate_system", "split_name"]
