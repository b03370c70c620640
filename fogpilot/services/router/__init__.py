"""``fogpilot router``: the Zenoh router of one host."""
