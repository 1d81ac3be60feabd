"""Scenario files shipped with drake-cable."""
