"""Shared plumbing of every fogpilot process: Zenoh bus, flags, lifecycle, stats, logging."""
