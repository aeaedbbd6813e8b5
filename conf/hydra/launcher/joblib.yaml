# Hydra's joblib launcher (hydra-joblib-launcher, a dependency of cogmap): the jobs of a sweep
# (-m) run in parallel, as processes, on this machine.
#
#   cogmap-pipeline -m hydra/launcher=joblib threads=1 seed=0,1,2,3
#   cogmap-pipeline -m hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=4 ablation=none,no_corr
#
# Keep n_jobs x threads <= the machine's cores. Without threads=..., each job's torch takes one
# thread per core, so two jobs on a 2-core machine run four threads on two cores: measured ~10x
# slower than one thread each. (threads is a key of the job's config, conf/config.yaml, which a
# launcher config cannot set, so it goes on the command line.)
# The keys are the plugin's own (validated against its schema of the same name).
n_jobs: -1          # -1: one job per core, for threads=1
backend: loky       # separate processes: no GIL sharing, each job sets its own torch threads
prefer: processes
verbose: 0
timeout: null
pre_dispatch: 2*n_jobs
batch_size: auto
