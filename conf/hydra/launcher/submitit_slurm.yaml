# A SLURM cluster: every job of a sweep (-m) is submitted as a SLURM job (one job array per
# sweep) through Hydra's submitit launcher.
#
# The plugin is NOT a dependency of cogmap. On the cluster install it next to cogmap first:
#     pip install hydra-submitit-launcher
# Hydra then validates this file against the plugin's schema of the same name (unknown keys are
# refused; every key below is one of the plugin's). Without the plugin, composing still works
# (--cfg hydra shows it) but a run fails at launch, unable to import the _target_.
#
# Jobs run `cogmap-train` / `cogmap-pipeline` on a compute node; finished stages are skipped and
# an interrupted stage resumes from its last checkpoint, so a job requeued after a timeout
# (max_num_timeout) carries on where it stopped.
#
# CPU jobs, one torch thread per allotted core (torch would otherwise count the node's cores):
#   cogmap-pipeline -m hydra/launcher=submitit_slurm hydra.launcher.partition=cpu \
#       'threads=${hydra:launcher.cpus_per_task}' seed=0,1,2,3
# One GPU per job:
#   cogmap-pipeline -m hydra/launcher=submitit_slurm trainer=gpu trainer.precision=16-mixed \
#       hydra.launcher.partition=gpu hydra.launcher.gpus_per_node=1 ablation=none,no_corr,random_lstm
# DDP, 2 nodes x 4 GPUs for each job (one SLURM task per GPU; Lightning reads SLURM's variables):
#   cogmap-train -m hydra/launcher=submitit_slurm stage=pretrain trainer=ddp trainer.devices=4 \
#       trainer.num_nodes=2 hydra.launcher.nodes=2 hydra.launcher.gpus_per_node=4 \
#       hydra.launcher.tasks_per_node=4 seed=0,1
_target_: hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
name: ${hydra.job.name}
partition: null            # the cluster's partition, e.g. hydra.launcher.partition=gpu
account: null
timeout_min: 240           # the quick pipeline takes ~15 min on 2 CPU cores; the paper's, hours
nodes: 1
tasks_per_node: 1          # = GPUs per node for DDP
cpus_per_task: 4
gpus_per_node: null        # e.g. 1 with trainer=gpu
mem_gb: 16                 # a paper-scale map stage holds ~3-4 GB
array_parallelism: 64      # jobs of one sweep running at once
max_num_timeout: 3         # requeue a job that hits timeout_min (it resumes) up to 3 times
signal_delay_s: 120
setup: null                # shell lines run before the job, e.g. ["module load cuda", "source venv/bin/activate"]
additional_parameters: {}  # other sbatch options, e.g. {mail-type: END}
