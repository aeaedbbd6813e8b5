"""What training measures about a network's states: position probes, the alignment of two
sheets of states, state memory, the navigation baselines and the probe-steered controller.
Below the stages: imports nothing of cogmap above the models (the report is cogmap.analysis)."""
