# Relative paths resolve against the directory cogmap is started from (the repository root).
data_dir: ${oc.env:COGMAP_DATA_DIR,data}
output_dir: ${hydra:runtime.output_dir}
# Where one stage writes its checkpoints, metrics and TensorBoard logs. cogmap-train: the run
# directory itself; cogmap-pipeline: one sub-directory per stage.
stage_dir: ${paths.output_dir}
