#!/bin/bash
# A vitrail render on a Slurm cluster (README "Photon mapping and the domain decomposition"):
# one MPI rank per node, threads inside each rank, the partition folder on a shared file
# system. The render checkpoints every 10 minutes; submitting the same job again after a
# failure (a node lost, the time limit reached) resumes from the last checkpoint, and the
# final image is bit-identical to an uninterrupted render.
#
#   vitrail partition scene.json --domains 16 -o /shared/scene16
#   sbatch --nodes=4 scripts/slurm/vitrail.sbatch /shared/scene16 /shared/out/nave.exr [vitrail options]
#
# A rank that dies is reported by Slurm with its task number and node; the other ranks end
# with it (--kill-on-bad-exit), and vitrail's own errors are one line and exit code 2.
#SBATCH --job-name=vitrail
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=32
#SBATCH --time=12:00:00
#SBATCH --output=vitrail-%j.log
#SBATCH --signal=TERM@120
set -euo pipefail
scene=${1:?usage: sbatch vitrail.sbatch PARTITION_DIR OUTPUT [vitrail render options]}
output=${2:?usage: sbatch vitrail.sbatch PARTITION_DIR OUTPUT [vitrail render options]}
shift 2
vitrail=${VITRAIL:-vitrail}
checkpoint=${output%.*}.checkpoint
threads=${SLURM_CPUS_PER_TASK:-0}

# --signal=TERM@120: two minutes before the time limit every rank gets SIGTERM, finishes the
# round in flight and writes the checkpoint and the image so far.
if [ -f "$checkpoint" ]; then
  echo "vitrail.sbatch: resuming from $checkpoint"
  exec srun --kill-on-bad-exit=1 --cpu-bind=none "$vitrail" render --resume "$checkpoint" --threads "$threads"
fi
exec srun --kill-on-bad-exit=1 --cpu-bind=none "$vitrail" render "$scene" -o "$output" --threads "$threads" \
  --checkpoint "$checkpoint" --checkpoint-every 10m "$@"
