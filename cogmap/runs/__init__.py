"""A run's files: writing them (io), one job at a time (lock), what a shared run may build
(trusted), what makes two runs the same (identity, saved_layout), checkpoints, shared stages and
snapshots."""
