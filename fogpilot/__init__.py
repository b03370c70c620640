"""fogpilot: fly a Crazyflie from a ground camera with blue-glove gestures and fog stabilization."""

__version__ = "0.1.0"
