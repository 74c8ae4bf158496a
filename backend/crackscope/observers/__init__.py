"""Observers: read a Simulation between calls of the compiled loop."""
