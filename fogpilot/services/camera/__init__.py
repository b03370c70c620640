"""``fogpilot camera``: frames from a webcam, a video file or a synthetic scene."""
