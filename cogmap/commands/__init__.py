"""The commands: cogmap-train, cogmap-pipeline, cogmap-world, cogmap-report (cogmap-snapshot is
cogmap.runs.snapshot), and what they share before Hydra composes (cli)."""
