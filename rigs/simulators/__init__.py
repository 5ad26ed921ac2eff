"""Protocol-faithful loopback simulators. Entry points: :class:`Lab`, :func:`serve`."""

from rigs.simulators.lab import Lab, serve

__all__ = ["Lab", "serve"]
