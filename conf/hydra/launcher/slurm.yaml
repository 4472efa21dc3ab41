# SLURM jobs through hydra-submitit-launcher (pip install -e '.[cluster]'): hydra/launcher=slurm.
# Set the partition, account and time for your cluster; GPUs and tasks per node for training (docs/scale.md).
defaults:
  - submitit_slurm

partition: null                # the cluster's default partition; hydra.launcher.partition=gpu
timeout_min: 240               # a job past it is requeued up to max_num_timeout times, and resumes
max_num_timeout: 3
nodes: 1
tasks_per_node: 1              # training: one task per GPU (= trainer.devices), Lightning reads SLURM's ranks
gpus_per_node: 0
cpus_per_task: 8
mem_gb: 32
array_parallelism: 64          # shards of one render running at once
account: null                  # hydra.launcher.account=myproject (qos, constraint, gres likewise)
additional_parameters: {}      # any other sbatch option, e.g. {reservation: myres}
