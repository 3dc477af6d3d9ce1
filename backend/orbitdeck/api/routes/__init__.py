"""HTTP routes, one router per resource (jobs, sweeps, presets, share links, exports, health)."""
