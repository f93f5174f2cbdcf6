"""Sensing and communication: each agent's view of its edges (delays, dropouts, rates, noise,
range, heading errors) and each agent's guidance clock. See docs/sensing.md."""
