"""Fog stabilizer: Kalman filtering, fog correction, flight logic and safety envelope.

The logic (``Stabilizer`` and its parts) takes messages and time in seconds and returns
commands; it never reads the clock, so the live service (``main``) and the Monte-Carlo
evaluation (``evaluate``) run the very same code.
"""
