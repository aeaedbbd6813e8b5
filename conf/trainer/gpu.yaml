# One CUDA device; `trainer.precision=16-mixed` (or bf16-mixed) for mixed precision.
defaults:
  - cpu
  - _self_
accelerator: gpu
devices: 1
deterministic: false
