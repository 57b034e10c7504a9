"""JSBSim flight: session, frame conversion at the JSBSim boundary, truth of a flown scenario."""

__all__ = ["frames", "session", "simulate"]
