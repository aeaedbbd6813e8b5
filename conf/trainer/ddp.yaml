# Lightning's DistributedDataParallel: one process per device, each on its share of every epoch's
# sequences, gradients averaged across processes after each backward (NCCL on GPUs, gloo on CPUs).
#   cogmap-train trainer=ddp                                           # every GPU of this machine
#   cogmap-train trainer=ddp trainer.accelerator=cpu trainer.devices=2 # 2 CPU processes (gloo)
#   cogmap-train trainer=ddp trainer.devices=4 trainer.num_nodes=2     # a cluster (SLURM, torchrun)
# Lightning starts the other processes itself by running the same command again (under Hydra,
# into the same run directory); under SLURM or torchrun it uses the processes they started
# (see conf/hydra/launcher/submitit_slurm.yaml).
#
# What changes against one process:
# - data.batch_size is per process: the paper's batch of 10 on 2 processes is data.batch_size=5.
# - Batch-norm statistics are per process. trainer.sync_batchnorm=true computes them over the
#   whole batch (GPUs only: torch's SyncBatchNorm has no CPU kernel).
# - A CPU process should get its share of the cores: threads=1 for 2 processes on 2 cores.
defaults:
  - cpu
  - _self_
accelerator: auto        # GPUs if there are any, else CPU
devices: auto            # all GPUs; on CPU auto is 1: set trainer.devices=N
num_nodes: 1
strategy: ddp            # every trainable part gets a gradient each step: no unused parameters
sync_batchnorm: false
deterministic: false     # see gpu.yaml
use_distributed_sampler: true   # each process iterates its own share of the shuffled sequences
