# One CUDA GPU. Every stage runs as on the CPU (the networks, data and masks follow the
# module's device); nothing but this group changes.
#   cogmap-pipeline trainer=gpu
#   cogmap-pipeline trainer=gpu trainer.precision=16-mixed     # mixed precision (any CUDA GPU)
#   cogmap-pipeline trainer=gpu trainer.precision=bf16-mixed   # Ampere and newer: no loss scaling
#   cogmap-pipeline trainer=gpu trainer.devices=[1]            # the second GPU
# With a GPU the data loading of the map stage (uint8 frames to float per item) can become the
# bottleneck: add data.num_workers=4 (or so).
defaults:
  - cpu
  - _self_
accelerator: gpu
devices: 1
precision: 32-true
# torch.use_deterministic_algorithms on CUDA refuses cuBLAS (LSTM, linear layers) unless
# CUBLAS_WORKSPACE_CONFIG=:4096:8 is set; runs stay seeded, but not bit-reproducible.
deterministic: false
benchmark: true          # shapes never change within a stage: let cuDNN choose its kernels once
