"""Operator and debugging tools: watch, up, record, plot, certs, the zenoh-cli codec."""
